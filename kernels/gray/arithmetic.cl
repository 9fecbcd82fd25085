/*
 * Grayscale processor PEs "addition", "subtraction", "multiplication", "absolute value".
 * Pointwise: no neighbourhood, no border.  Work-group: (1, 1, 1), one fovea.
 *   gray_add/sub/mul          : two gray foveas           (reference: a + b, a - b, a * b in float32)
 *   gray_add/sub/mul_scalar   : a gray fovea and a scalar (the instruction's immediate)
 *   gray_abs                  : |a|
 * IEEE single precision, so the result equals NumPy's float32 arithmetic bit for bit.
 */
#include "common/foveacl.h"

#define GRAY_POINTWISE_KERNEL(NAME, PARAMS, EXPR)                                                   \
    FCL_FOVEA_KERNEL void NAME(__global const gray_vec_t *restrict a PARAMS,                  \
                               __global gray_vec_t *restrict dst FCL_FOVEA_LIST_ARG) {                           \
        const size_t base = FCL_FOVEA() * GRAY_VECS_PER_FOVEA;                                      \
        FCL_PIPELINE                                                                                \
        for (int i = 0; i < GRAY_VECS_PER_FOVEA; ++i) {                                             \
            const gray_vec_t x = a[base + i];                                                       \
            dst[base + i] = (EXPR);                                                                 \
        }                                                                                           \
    }

/* the second operand, comma included; empty for the one-operand PE */
#define TWO_FOVEAS , __global const gray_vec_t *restrict b
#define ONE_SCALAR , const float s
#define NO_OPERAND

GRAY_POINTWISE_KERNEL(gray_add, TWO_FOVEAS, x + b[base + i])
GRAY_POINTWISE_KERNEL(gray_sub, TWO_FOVEAS, x - b[base + i])
GRAY_POINTWISE_KERNEL(gray_mul, TWO_FOVEAS, x * b[base + i])
GRAY_POINTWISE_KERNEL(gray_add_scalar, ONE_SCALAR, x + s)
GRAY_POINTWISE_KERNEL(gray_sub_scalar, ONE_SCALAR, x - s)
GRAY_POINTWISE_KERNEL(gray_mul_scalar, ONE_SCALAR, x * s)
/* |x| by clearing the sign bit: exact, and no out-of-line fabs() call on PoCL 3 */
GRAY_POINTWISE_KERNEL(gray_abs, NO_OPERAND, as_float16(as_uint16(x) & (uint16)(0x7fffffffu)))
