/*
 * Grayscale processor PEs "addition", "subtraction", "multiplication", "absolute value".
 * Pointwise: no neighbourhood, no border.  Work-group: (1, 1, 1), one fovea.
 *   gray_add/sub/mul          : two gray foveas           (reference: a + b, a - b, a * b in float32)
 *   gray_add/sub/mul_scalar   : a gray fovea and a scalar (the instruction's immediate)
 *   gray_abs                  : |a|
 * Every kernel has the signature (a, b, scalar, dst): unused operands get a and 0.
 * IEEE single precision, so the result equals NumPy's float32 arithmetic bit for bit.
 */
#include "common/foveacl.h"

/* Applies EXPR, an expression of x = A[i], y = B[i] and the scalar s, to one fovea.  A statement. */
#define GRAY_POINTWISE_SWEEP(A, B, S, DST, EXPR)                                                    \
    {                                                                                               \
        const float s = (S);                                                                        \
        FCL_PIPELINE                                                                                \
        for (int fcl_i = 0; fcl_i < GRAY_VECS_PER_FOVEA; ++fcl_i) {                                 \
            const gray_vec_t x = (A)[fcl_i], y = (B)[fcl_i];                                        \
            (DST)[fcl_i] = (EXPR);                                                                  \
        }                                                                                           \
    }

/* |x| by clearing the sign bit: exact, and no out-of-line fabs() call on PoCL 3 */
#define GRAY_ABS(x) as_float16(as_uint16(x) & (uint16)(0x7fffffffu))

/* every PE takes a, b and s; the one-operand and scalar PEs get a as b, the others s = 0 */
#define GRAY_POINTWISE_KERNEL(NAME, EXPR)                                                           \
    FCL_FOVEA_KERNEL void NAME(__global const gray_vec_t *restrict a,                               \
                               __global const gray_vec_t *restrict b, const float scalar,           \
                               __global gray_vec_t *restrict dst FCL_FOVEA_LIST_ARG) {              \
        const size_t base = FCL_FOVEA() * GRAY_VECS_PER_FOVEA;                                      \
        GRAY_POINTWISE_SWEEP(a + base, b + base, scalar, dst + base, EXPR);                         \
    }

GRAY_POINTWISE_KERNEL(gray_add, x + y)
GRAY_POINTWISE_KERNEL(gray_sub, x - y)
GRAY_POINTWISE_KERNEL(gray_mul, x * y)
GRAY_POINTWISE_KERNEL(gray_add_scalar, x + s)
GRAY_POINTWISE_KERNEL(gray_sub_scalar, x - s)
GRAY_POINTWISE_KERNEL(gray_mul_scalar, x * s)
GRAY_POINTWISE_KERNEL(gray_abs, GRAY_ABS(x))
