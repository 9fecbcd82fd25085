/*
 * Grayscale processor PEs "addition", "subtraction", "multiplication", "absolute value".
 * Pointwise: no neighbourhood, no border.  Work-group: (1, 1, 1), one fovea.
 *   gray_add/sub/mul          : two gray foveas           (reference: a + b, a - b, a * b in float32)
 *   gray_add/sub/mul_imm      : a gray fovea and a scalar (the instruction's immediate)
 *   gray_abs                  : |a|
 * IEEE single precision, so the result equals NumPy's float32 arithmetic bit for bit.
 * Built with -DFOVEACL_WORK_ITEMS=W: Work-group: (W, 1, 1), W lanes of one fovea (common/foveacl.h).
 */
#include "gray/pointwise.h"

#define PE_gray_add(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                                      \
    GRAY_POINTWISE_SWEEP(A, B, IMM, DST, x + y)
#define PE_gray_sub(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                                      \
    GRAY_POINTWISE_SWEEP(A, B, IMM, DST, x - y)
#define PE_gray_mul(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                                      \
    GRAY_POINTWISE_SWEEP(A, B, IMM, DST, x * y)
#define PE_gray_abs(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                                      \
    GRAY_POINTWISE_SWEEP(A, B, IMM, DST, GRAY_ABS(x))
#define PE_gray_add_imm(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                                  \
    GRAY_POINTWISE_SWEEP(A, B, IMM, DST, x + s)
#define PE_gray_sub_imm(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                                  \
    GRAY_POINTWISE_SWEEP(A, B, IMM, DST, x - s)
#define PE_gray_mul_imm(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                                  \
    GRAY_POINTWISE_SWEEP(A, B, IMM, DST, x * s)

FCL_PE_KERNEL(gray_add, G, G, G)
FCL_PE_KERNEL(gray_sub, G, G, G)
FCL_PE_KERNEL(gray_mul, G, G, G)
FCL_PE_KERNEL(gray_abs, G, G, G)
FCL_PE_KERNEL(gray_add_imm, G, G, G)
FCL_PE_KERNEL(gray_sub_imm, G, G, G)
FCL_PE_KERNEL(gray_mul_imm, G, G, G)
