/*
 * Grayscale processor PE "threshold": out = x > level, written as a packed binary fovea, so the
 * result lands in the binary processor's memory directly.
 *   gray_threshold      : level is the immediate (one scalar for the whole batch)
 *   gray_threshold_map  : level is a second gray fovea (a per-pixel, space-variant threshold)
 * Reference: x > level (NumPy / cv2.compare with CMP_GT).  Pointwise: no border.
 * Work-group: (1, 1, 1), one fovea.  Status word per fovea in flags[] when built with FOVEACL_FLAGS.
 */
#include "common/foveacl.h"

/* 16 comparison lanes (-1 true, 0 false) to 16 bits, lane i -> bit i */
inline uint gray_lanes_to_bits(const int16 lanes) {
    const int16 weights = (int16)(1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096, 8192,
                                  16384, 32768);
    const int16 b = lanes & weights;
    const int8 b8 = b.lo | b.hi;
    const int4 b4 = b8.lo | b8.hi;
    const int2 b2 = b4.lo | b4.hi;
    return (uint)(b2.x | b2.y);
}

#define GRAY_THRESHOLD_BODY(LEVEL)                                                                  \
    const size_t fovea = get_group_id(0);                                                           \
    const size_t base = fovea * GRAY_VECS_PER_FOVEA;                                                \
    fcl_status_t status = fcl_status_init();                                                        \
    FCL_PIPELINE                                                                                    \
    for (int y = 0; y < FOVEA_SIZE; ++y) {                                                          \
        ulong words[2] = {0UL, 0UL};                                                                \
        FCL_UNROLL                                                                                  \
        for (int j = 0; j < GRAY_VECS_PER_ROW; ++j) {                                               \
            const size_t i = base + y * GRAY_VECS_PER_ROW + j;                                      \
            const ulong bits = gray_lanes_to_bits(src[i] > (LEVEL));                                \
            words[j / 4] |= bits << (16 * (j % 4));                                                 \
        }                                                                                           \
        const bin_row_t row = (bin_row_t)(words[0], words[1]);                                      \
        const size_t r = fovea * FOVEA_SIZE + y;                                                    \
        if (FOVEACL_FLAGS) fcl_status_row(&status, row, dst[r]);                                    \
        dst[r] = row;                                                                               \
    }                                                                                               \
    if (FOVEACL_FLAGS) flags[fovea] = fcl_status_word(status);

FCL_FOVEA_KERNEL void gray_threshold(__global const gray_vec_t *src, __global bin_row_t *dst,
                                     __global uint *flags, const float level) {
    GRAY_THRESHOLD_BODY((gray_vec_t)(level))
}

FCL_FOVEA_KERNEL void gray_threshold_map(__global const gray_vec_t *src,
                                         __global const gray_vec_t *level, __global bin_row_t *dst,
                                         __global uint *flags) {
    GRAY_THRESHOLD_BODY(level[i])
}
