/*
 * Binary processor PE "reconstruction": binary reconstruction by dilation, 8-connected.
 * Reference: skimage.morphology.reconstruction(marker & mask, mask) (method "dilation", 3x3 footprint).
 *
 * Both operands (a = marker, b = mask) are copied into two __local memories of 128 rows, the
 * scratch BRAM the body names fcl_grown and fcl_limit (BIN_RECONSTRUCT_SCRATCH declares them).  The
 * marker then grows by geodesic dilation, (3x3 dilation) AND mask, applied row by row in place, in
 * a downward and an upward sweep; inside a row, the dilation repeats until the row is stable, so a
 * run of mask pixels touched by the marker fills in one visit.  Passes repeat until one leaves the
 * global change flag clear.  Every changing pass adds at least one pixel, so RECON_MAX_PASSES =
 * FOVEA_PIXELS + 1 fixed passes always reach the fixed point: the bound is there for the hardware,
 * not a truncation.
 *
 * Border: outside pixels are 0 (they are never part of the mask).  Work-group: (1, 1, 1), one fovea.
 * Built with -DFOVEACL_WORK_ITEMS=W: Work-group: (W, 1, 1), W lanes of one fovea (common/foveacl.h).
 */
#include "common/foveacl.h"

#define RECON_MAX_PASSES (FOVEA_PIXELS + 1)

/* one-column shifts of a row with zero fill, written as lane operations on the 128-bit row */
inline bin_row_t row_west(const bin_row_t v) {
    return (v << 1) | FCL_SHUFFLE2(ulong2, (bin_row_t)(0UL), v >> 63, 0, 2);
}

inline bin_row_t row_east(const bin_row_t v) {
    return (v >> 1) | FCL_SHUFFLE2(ulong2, v << 63, (bin_row_t)(0UL), 1, 2);
}

inline bin_row_t row_spread(const bin_row_t v) {
    return v | row_west(v) | row_east(v);
}

/* one geodesic step on row y with its neighbours as they are now; returns nonzero on change */
inline int recon_row(__local bin_row_t *marker, __local const bin_row_t *mask, const int y) {
    const bin_row_t zero = (bin_row_t)(0UL);
    const bin_row_t above = y > 0 ? marker[y - 1] : zero;
    const bin_row_t below = y < FOVEA_SIZE - 1 ? marker[y + 1] : zero;
    const bin_row_t old = marker[y];
    bin_row_t cur = row_spread(above | old | below) & mask[y];
    FCL_PIPELINE
    for (int t = 0; t < FOVEA_SIZE; ++t) {
        const bin_row_t next = row_spread(cur) & mask[y];
        if (next.x == cur.x && next.y == cur.y) break;
        cur = next;
    }
    marker[y] = cur;
    return cur.x != old.x || cur.y != old.y;
}

/* grow GROWN (already ANDed with LIMIT) to the reconstruction; both are 128 local rows */
inline void bin_reconstruct_rows(__local bin_row_t *grown, __local const bin_row_t *limit) {
    for (int pass = 0; pass < RECON_MAX_PASSES; ++pass) {
        int change = 0;
        for (int y = 0; y < FOVEA_SIZE; ++y) change |= recon_row(grown, limit, y);
        for (int y = FOVEA_SIZE - 1; y >= 0; --y) change |= recon_row(grown, limit, y);
        if (!change) break;
    }
}

/* rows 4i .. 4i+3 of a local row array as one beat */
inline bin_beat_t bin_rows_beat(__local const bin_row_t *rows, const int i) {
    const int y = i * BIN_ROWS_PER_BEAT;
    const ulong4 top = FCL_SHUFFLE2(ulong4, rows[y], rows[y + 1], 0, 1, 2, 3);
    const ulong4 bottom = FCL_SHUFFLE2(ulong4, rows[y + 2], rows[y + 3], 0, 1, 2, 3);
    return FCL_SHUFFLE2(ulong8, top, bottom, 0, 1, 2, 3, 4, 5, 6, 7);
}

/* the two row memories of the reconstruction, at kernel scope */
#define BIN_RECONSTRUCT_SCRATCH                                                                     \
    __local bin_row_t fcl_grown[FOVEA_SIZE];                                                        \
    __local bin_row_t fcl_limit[FOVEA_SIZE];

/* MARKER & MASK (beats, global or local) into the row memories.  A statement. */
#define BIN_LOAD_ROWS(MARKER, MASK)                                                                 \
    {                                                                                               \
        FCL_PIPELINE                                                                                \
        for (int fcl_i = FCL_LANE(); fcl_i < BIN_BEATS_PER_FOVEA; fcl_i += FCL_LANES) {             \
            const bin_beat_t fcl_m = (MASK)[fcl_i], fcl_g = (MARKER)[fcl_i] & fcl_m;                \
            const int fcl_y = fcl_i * BIN_ROWS_PER_BEAT;                                            \
            fcl_limit[fcl_y] = fcl_m.s01;                                                           \
            fcl_limit[fcl_y + 1] = fcl_m.s23;                                                       \
            fcl_limit[fcl_y + 2] = fcl_m.s45;                                                       \
            fcl_limit[fcl_y + 3] = fcl_m.s67;                                                       \
            fcl_grown[fcl_y] = fcl_g.s01;                                                           \
            fcl_grown[fcl_y + 1] = fcl_g.s23;                                                       \
            fcl_grown[fcl_y + 2] = fcl_g.s45;                                                       \
            fcl_grown[fcl_y + 3] = fcl_g.s67;                                                       \
        }                                                                                           \
    }

/* the grown rows out as beats into DST, with the status of the result.  A statement. */
#define BIN_STORE_ROWS(DST, WITH_STATUS, STATUS)                                                    \
    {                                                                                               \
        FCL_PIPELINE                                                                                \
        for (int fcl_i = FCL_LANE(); fcl_i < BIN_BEATS_PER_FOVEA; fcl_i += FCL_LANES) {             \
            const bin_beat_t fcl_beat = bin_rows_beat(fcl_grown, fcl_i);                            \
            if (WITH_STATUS) fcl_status_beat((STATUS), fcl_beat, (DST)[fcl_i]);                     \
            (DST)[fcl_i] = fcl_beat;                                                                \
        }                                                                                           \
    }

/* the lanes load and store their beats; lane 0 grows the whole fovea between (foveacl.h) */
#define PE_binary_reconstruct(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                            \
    {                                                                                               \
        BIN_LOAD_ROWS(A, B)                                                                         \
        FCL_LANE_BARRIER();                                                                         \
        if (FCL_LANE() == 0) bin_reconstruct_rows(fcl_grown, fcl_limit);                            \
        FCL_LANE_BARRIER();                                                                         \
        BIN_STORE_ROWS(DST, WITH_STATUS, STATUS)                                                    \
    }

FCL_PE_KERNEL_WITH_SCRATCH(binary_reconstruct, B, B, B, BIN_RECONSTRUCT_SCRATCH)
