/*
 * Binary processor PEs "AND", "OR", "XOR" (two inputs, one output) and "NOT".
 * Pointwise: no neighbourhood, no border.  Work-group: (1, 1, 1), one fovea.
 * Reference: NumPy's &, |, ^, ~ on bool arrays (cv2.bitwise_*).
 */
#include "common/foveacl.h"

/*
 * Applies EXPR, an expression of x = A[i] and y = B[i], to the 32 beats of one fovea (global or
 * local memory), accumulating the output's status into *STATUS when WITH_STATUS.  A statement.
 */
#define BIN_POINTWISE_SWEEP(A, B, DST, EXPR, WITH_STATUS, STATUS)                                   \
    {                                                                                               \
        FCL_PIPELINE                                                                                \
        for (int fcl_i = 0; fcl_i < BIN_BEATS_PER_FOVEA; ++fcl_i) {                                 \
            const bin_beat_t x = (A)[fcl_i], y = (B)[fcl_i];                                        \
            const bin_beat_t fcl_out = (EXPR);                                                      \
            if (WITH_STATUS) fcl_status_beat((STATUS), fcl_out, (DST)[fcl_i]);                      \
            (DST)[fcl_i] = fcl_out;                                                                 \
        }                                                                                           \
    }

#define BIN_POINTWISE_KERNEL(NAME, EXPR)                                                            \
    FCL_FOVEA_KERNEL void NAME(__global const bin_beat_t *restrict a,                               \
                               __global const bin_beat_t *restrict b,                               \
                               __global bin_beat_t *restrict dst,                                   \
                               __global uint *restrict flags FCL_FOVEA_LIST_ARG) {                  \
        const size_t fovea = FCL_FOVEA();                                                           \
        const size_t base = fovea * BIN_BEATS_PER_FOVEA;                                            \
        fcl_status_t status;                                                                        \
        fcl_status_init(&status);                                                                   \
        BIN_POINTWISE_SWEEP(a + base, b + base, dst + base, EXPR, FOVEACL_FLAGS, &status);          \
        if (FOVEACL_FLAGS) flags[fovea] = fcl_status_word(&status);                                 \
    }

/* NOT reads one operand: the host passes it as both a and b */
BIN_POINTWISE_KERNEL(binary_and, x & y)
BIN_POINTWISE_KERNEL(binary_or, x | y)
BIN_POINTWISE_KERNEL(binary_xor, x ^ y)
BIN_POINTWISE_KERNEL(binary_not, ~x)
