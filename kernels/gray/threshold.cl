/*
 * Grayscale processor PE "threshold": out = x > level, written as a packed binary fovea, so the
 * result lands in the binary processor's memory directly.
 *   gray_threshold      : level is the immediate (one scalar for the whole batch)
 *   gray_threshold_map  : level is a second gray fovea (a per-pixel, space-variant threshold)
 * Reference: x > level (NumPy / cv2.compare with CMP_GT).  Pointwise: no border.
 * Work-group: (1, 1, 1), one fovea.  Status word per fovea in flags[] when built with FOVEACL_FLAGS.
 */
#include "common/foveacl.h"

#define GRAY_THRESHOLD_BODY(LEVEL)                                                                  \
    const size_t fovea = FCL_FOVEA();                                                               \
    const size_t base = fovea * GRAY_VECS_PER_FOVEA;                                                \
    fcl_row_status_t status;                                                                    \
    fcl_row_status_init(&status);                                                        \
    FCL_PIPELINE                                                                                    \
    for (int y = 0; y < FOVEA_SIZE; ++y) {                                                          \
        ulong low = 0UL, high = 0UL; /* columns 0..63 and 64..127 */                                \
        FCL_UNROLL                                                                                  \
        for (int j = 0; j < GRAY_VECS_PER_ROW / 2; ++j) {                                           \
            const size_t i = base + y * GRAY_VECS_PER_ROW + j;                                      \
            low |= (ulong)fcl_lanes_to_bits(src[i] > (LEVEL)) << (16 * j);                         \
        }                                                                                           \
        FCL_UNROLL                                                                                  \
        for (int j = GRAY_VECS_PER_ROW / 2; j < GRAY_VECS_PER_ROW; ++j) {                           \
            const size_t i = base + y * GRAY_VECS_PER_ROW + j;                                      \
            high |= (ulong)fcl_lanes_to_bits(src[i] > (LEVEL)) << (16 * (j - 4));                  \
        }                                                                                           \
        const bin_row_t row = fcl_row(low, high);                                               \
        const size_t r = fovea * FOVEA_SIZE + y;                                                    \
        if (FOVEACL_FLAGS) fcl_row_status(&status, row, dst[r]);                                    \
        dst[r] = row;                                                                               \
    }                                                                                               \
    if (FOVEACL_FLAGS) flags[fovea] = fcl_row_status_word(&status);

FCL_FOVEA_KERNEL void gray_threshold(__global const gray_vec_t *src, __global bin_row_t *dst,
                                     __global uint *flags,
                                     const float level FCL_FOVEA_LIST_ARG) {
    GRAY_THRESHOLD_BODY((gray_vec_t)(level))
}

FCL_FOVEA_KERNEL void gray_threshold_map(__global const gray_vec_t *src,
                                         __global const gray_vec_t *level, __global bin_row_t *dst,
                                         __global uint *flags FCL_FOVEA_LIST_ARG) {
    GRAY_THRESHOLD_BODY(level[i])
}
