/*
 * Binary processor: the three-line input buffer of Fig. 13 feeding a linear array of 128 one-bit PEs.
 *
 * A binary fovea streams through the kernel as 32 beats of four 128-bit rows (ulong8: row r of the beat
 * is lanes 2r (columns 0..63) and 2r+1 (columns 64..127)).  The line buffer holds three beats (above,
 * centre, below) in registers; west and east neighbours are one-bit shifts with carry between the
 * two 64-bit halves of a row, north and south neighbours are lane shuffles.  Every PE is pure bit
 * logic: all 128 pixels of a row, four rows per step.
 *
 * Border rule: pixels outside the fovea read as FILL (0 or 1 for every bit).  FILL = 1 for erosion
 * and 0 for dilation means "outside pixels do not take part", as cv2.erode / cv2.dilate with their
 * default border value.
 *
 * Sources and target are distinct memories (restrict), as the FPGA's three slot addresses are.
 */
#ifndef FOVEACL_BINARY_WINDOW3X3_H
#define FOVEACL_BINARY_WINDOW3X3_H

#include "common/foveacl.h"

/* Lane moves are one permute each on a SIMD CPU and plain wiring on an FPGA. */

/* each pixel takes its west neighbour (column - 1); FILL enters at column 0 */
inline bin_beat_t bin_shift_west(const bin_beat_t v, const ulong fill) {
    const bin_beat_t carry =
        FCL_SHUFFLE2(ulong8, (bin_beat_t)(fill & 1UL), v >> 63, 0, 8, 0, 10, 0, 12, 0, 14);
    return (v << 1) | carry;
}

/* each pixel takes its east neighbour (column + 1); FILL enters at column 127 */
inline bin_beat_t bin_shift_east(const bin_beat_t v, const ulong fill) {
    const bin_beat_t carry =
        FCL_SHUFFLE2(ulong8, v << 63, (bin_beat_t)(fill << 63), 1, 8, 3, 8, 5, 8, 7, 8);
    return (v >> 1) | carry;
}

/* rows r-1 of the four rows of CUR, the first coming from the last row of PREV */
inline bin_beat_t bin_north(const bin_beat_t prev, const bin_beat_t cur) {
    return FCL_SHUFFLE2(ulong8, prev, cur, 6, 7, 8, 9, 10, 11, 12, 13);
}

/* rows r+1 of the four rows of CUR, the last coming from the first row of NEXT */
inline bin_beat_t bin_south(const bin_beat_t cur, const bin_beat_t next) {
    return FCL_SHUFFLE2(ulong8, cur, next, 2, 3, 4, 5, 6, 7, 8, 9);
}

/*
 * Applies a two-stage PE to one fovea, as the hardware's row pipeline:
 *   ROW_PE(w, c, e)          combines each row with its west and east neighbours into the value the
 *                            rows above and below contribute;
 *   OUT_PE(n, h, w, c, e, s) gives the output from that value of the rows above (n), of the
 *                            centre row (h) and of the rows below (s), and the centre row's own
 *                            west, centre and east pixels (a PE that needs only n, h and s lets
 *                            the compiler drop w, c and e from the line buffer's registers).
 * SRC and DST point at the fovea's first beat (global or local memory); FILL (0UL or ~0UL) is the
 * border value.  The line buffer is three beats of registers.  When WITH_STATUS, the output's
 * status is accumulated into *STATUS (an fcl_status_t).  Lane FCL_LANE() sweeps a band of
 * BIN_BAND_BEATS beats, its line buffer primed with the beat above the band (the outside for the
 * first band: the same value the border gives).  A statement.
 */
#define BIN_BEAT_LANES FCL_SHARING_LANES(BIN_BEATS_PER_FOVEA)
#define BIN_BAND_BEATS (BIN_BEATS_PER_FOVEA / BIN_BEAT_LANES)
#define BIN_WINDOW_SWEEP(SRC, DST, FILL, ROW_PE, OUT_PE, WITH_STATUS, STATUS)                       \
    if (FCL_LANE() < BIN_BEAT_LANES) {                                                              \
        const bin_beat_t fcl_outside = (bin_beat_t)(FILL);                                          \
        const int fcl_first = FCL_LANE() * BIN_BAND_BEATS;                                          \
        const bin_beat_t fcl_p = fcl_first > 0 ? (SRC)[fcl_first - 1] : fcl_outside;                \
        bin_beat_t fcl_c = (SRC)[fcl_first];                                                        \
        bin_beat_t fcl_w = bin_shift_west(fcl_c, FILL), fcl_e = bin_shift_east(fcl_c, FILL);        \
        bin_beat_t fcl_h = ROW_PE(fcl_w, fcl_c, fcl_e);                                             \
        bin_beat_t fcl_h_above =                                                                    \
            ROW_PE(bin_shift_west(fcl_p, FILL), fcl_p, bin_shift_east(fcl_p, FILL));                \
        FCL_PIPELINE                                                                                \
        for (int fcl_i = fcl_first; fcl_i < fcl_first + BIN_BAND_BEATS; ++fcl_i) {                  \
            const bin_beat_t fcl_c_next =                                                           \
                fcl_i + 1 < BIN_BEATS_PER_FOVEA ? (SRC)[fcl_i + 1] : fcl_outside;                   \
            const bin_beat_t fcl_w_next = bin_shift_west(fcl_c_next, FILL);                         \
            const bin_beat_t fcl_e_next = bin_shift_east(fcl_c_next, FILL);                         \
            const bin_beat_t fcl_h_next = ROW_PE(fcl_w_next, fcl_c_next, fcl_e_next);               \
            const bin_beat_t fcl_out = OUT_PE(bin_north(fcl_h_above, fcl_h), fcl_h, fcl_w, fcl_c,   \
                                              fcl_e, bin_south(fcl_h, fcl_h_next));                 \
            if (WITH_STATUS) fcl_status_beat((STATUS), fcl_out, (DST)[fcl_i]);                      \
            (DST)[fcl_i] = fcl_out;                                                                 \
            fcl_h_above = fcl_h;                                                                    \
            fcl_w = fcl_w_next;                                                                     \
            fcl_c = fcl_c_next;                                                                     \
            fcl_e = fcl_e_next;                                                                     \
            fcl_h = fcl_h_next;                                                                     \
        }                                                                                           \
    }


#endif /* FOVEACL_BINARY_WINDOW3X3_H */
