/*
 * Grayscale processor PE "threshold": out = x > level, written as a packed binary fovea, so the
 * result lands in the binary processor's memory directly.
 *   gray_threshold      : level is the immediate (one scalar for the whole batch)
 *   gray_threshold_map  : level is the second source, a gray fovea (a per-pixel, space-variant
 *                         threshold)
 * Reference: x > level (NumPy / cv2.compare with CMP_GT).  Pointwise: no border.
 * Work-group: (1, 1, 1), one fovea.  Status word per fovea in flags[] when built with FOVEACL_FLAGS.
 * Built with -DFOVEACL_WORK_ITEMS=W: Work-group: (W, 1, 1), W lanes of one fovea (common/foveacl.h).
 */
#include "common/foveacl.h"

/* four 64-bit halves of rows to the 4 x 128-bit row beat they make */
inline bin_beat_t gray_beat(const ulong l0, const ulong h0, const ulong l1, const ulong h1,
                            const ulong l2, const ulong h2, const ulong l3, const ulong h3) {
    const ulong4 top = FCL_SHUFFLE2(ulong4, fcl_row(l0, h0), fcl_row(l1, h1), 0, 1, 2, 3);
    const ulong4 bottom = FCL_SHUFFLE2(ulong4, fcl_row(l2, h2), fcl_row(l3, h3), 0, 1, 2, 3);
    return FCL_SHUFFLE2(ulong8, top, bottom, 0, 1, 2, 3, 4, 5, 6, 7);
}

/* the 64 bits of row Y, columns 64*HALF .. 64*HALF+63; LEVEL is an expression of fcl_j */
#define GRAY_HALF_ROW_BITS(SRC, LEVEL, Y, HALF, BITS)                                               \
    ulong BITS = 0UL;                                                                               \
    FCL_UNROLL                                                                                      \
    for (int fcl_k = 0; fcl_k < GRAY_VECS_PER_ROW / 2; ++fcl_k) {                                   \
        const int fcl_j = (Y) * GRAY_VECS_PER_ROW + (HALF) * GRAY_VECS_PER_ROW / 2 + fcl_k;         \
        BITS |= (ulong)fcl_lanes_to_bits((SRC)[fcl_j] > (LEVEL)) << (16 * fcl_k);                   \
    }

/*
 * Thresholds one fovea: SRC points at its first gray vector, DST at its first binary beat; LEVEL is
 * an expression of fcl_j, the gray vector's index in the fovea.  A statement.
 */
#define GRAY_THRESHOLD_SWEEP(SRC, LEVEL, DST, WITH_STATUS, STATUS)                                  \
    {                                                                                               \
        FCL_PIPELINE                                                                                \
        for (int fcl_i = FCL_LANE(); fcl_i < BIN_BEATS_PER_FOVEA; fcl_i += FCL_LANES) {             \
            const int fcl_y = fcl_i * BIN_ROWS_PER_BEAT;                                            \
            GRAY_HALF_ROW_BITS(SRC, LEVEL, fcl_y, 0, fcl_l0)                                        \
            GRAY_HALF_ROW_BITS(SRC, LEVEL, fcl_y, 1, fcl_h0)                                        \
            GRAY_HALF_ROW_BITS(SRC, LEVEL, fcl_y + 1, 0, fcl_l1)                                    \
            GRAY_HALF_ROW_BITS(SRC, LEVEL, fcl_y + 1, 1, fcl_h1)                                    \
            GRAY_HALF_ROW_BITS(SRC, LEVEL, fcl_y + 2, 0, fcl_l2)                                    \
            GRAY_HALF_ROW_BITS(SRC, LEVEL, fcl_y + 2, 1, fcl_h2)                                    \
            GRAY_HALF_ROW_BITS(SRC, LEVEL, fcl_y + 3, 0, fcl_l3)                                    \
            GRAY_HALF_ROW_BITS(SRC, LEVEL, fcl_y + 3, 1, fcl_h3)                                    \
            const bin_beat_t fcl_out = gray_beat(fcl_l0, fcl_h0, fcl_l1, fcl_h1, fcl_l2, fcl_h2,    \
                                                 fcl_l3, fcl_h3);                                   \
            if (WITH_STATUS) fcl_status_beat((STATUS), fcl_out, (DST)[fcl_i]);                      \
            (DST)[fcl_i] = fcl_out;                                                                 \
        }                                                                                           \
    }

#define PE_gray_threshold(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                                \
    GRAY_THRESHOLD_SWEEP(A, (gray_vec_t)(IMM), DST, WITH_STATUS, STATUS)
#define PE_gray_threshold_map(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                            \
    GRAY_THRESHOLD_SWEEP(A, (B)[fcl_j], DST, WITH_STATUS, STATUS)

FCL_PE_KERNEL(gray_threshold, G, G, B)
FCL_PE_KERNEL(gray_threshold_map, G, G, B)
