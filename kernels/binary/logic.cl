/*
 * Binary processor PEs "AND", "OR", "XOR" (two inputs, one output) and "NOT".
 * Pointwise: no neighbourhood, no border.  Work-group: (1, 1, 1), one fovea.
 * Reference: NumPy's &, |, ^, ~ on bool arrays (cv2.bitwise_*).
 */
#include "common/foveacl.h"

#define BIN_POINTWISE_KERNEL(NAME, PARAMS, EXPR)                                                    \
    FCL_FOVEA_KERNEL void NAME(__global const bin_beat_t *restrict a PARAMS,                  \
                               __global bin_beat_t *restrict dst,                               \
                               __global uint *restrict flags FCL_FOVEA_LIST_ARG) {              \
        const size_t fovea = FCL_FOVEA();                                                           \
        const size_t base = fovea * BIN_BEATS_PER_FOVEA;                                            \
        fcl_status_t status;                                                                        \
        fcl_status_init(&status);                                                    \
        FCL_PIPELINE                                                                                \
        for (int i = 0; i < BIN_BEATS_PER_FOVEA; ++i) {                                             \
            const bin_beat_t x = a[base + i];                                                       \
            const bin_beat_t out = (EXPR);                                                          \
            if (FOVEACL_FLAGS) fcl_status_beat(&status, out, dst[base + i]);                        \
            dst[base + i] = out;                                                                    \
        }                                                                                           \
        if (FOVEACL_FLAGS) flags[fovea] = fcl_status_word(&status);                                  \
    }

/* the second operand, comma included; empty for NOT */
#define TWO_FOVEAS , __global const bin_beat_t *restrict b
#define NO_OPERAND

BIN_POINTWISE_KERNEL(binary_and, TWO_FOVEAS, x & b[base + i])
BIN_POINTWISE_KERNEL(binary_or, TWO_FOVEAS, x | b[base + i])
BIN_POINTWISE_KERNEL(binary_xor, TWO_FOVEAS, x ^ b[base + i])
BIN_POINTWISE_KERNEL(binary_not, NO_OPERAND, ~x)
