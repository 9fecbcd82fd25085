/*
 * Grayscale processor: the three-line input buffer and 3x3 window generator of Fig. 12.
 *
 * The fovea is swept in 8 vertical strips of 16 pixels (one gray_vec_t wide).  Down each strip a
 * window of three rows (above, centre, below) is held in registers; each row is kept as itself and
 * shifted one column west and east, so the nine taps of 16 pixels are ready for the processing
 * element (PE) at once.  On an FPGA the window is a partitioned shift register fed by the line
 * buffer; on a CPU it is 9 vector registers.  A window PE is an inline function or macro
 * gray_vec_t PE(gray_window_t window, float imm), swept over a fovea by GRAY_WINDOW_SWEEP.
 *
 * Border rule: replicate.  Row -1 is row 0, row 128 is row 127, column -1 is column 0 and column 128 is
 * column 127 (clamped addressing, as the FPGA's line buffers do).
 *
 * Not in place: a strip reads its neighbour strips' edge columns, which an in-place sweep would have
 * overwritten, so dst must not alias src (the host always gives a distinct target).
 */
#ifndef FOVEACL_GRAY_WINDOW3X3_H
#define FOVEACL_GRAY_WINDOW3X3_H

#include "common/foveacl.h"

typedef struct {
    gray_vec_t nw, n, ne;
    gray_vec_t w, c, e;
    gray_vec_t sw, s, se;
} gray_window_t;

/* one row of a strip with its west- and east-shifted copies */
typedef struct {
    gray_vec_t w, c, e;
} gray_taps_t;

/* the row's 16 pixels of STRIP and their west / east neighbours (one permute each on a SIMD CPU,
 * plain wiring on an FPGA); defined for global rows and for local (fused) rows */
#define GRAY_TAPS_FUNCTION(NAME, SPACE)                                                             \
    inline gray_taps_t NAME(SPACE const gray_vec_t *row, const int strip) {                         \
        const gray_vec_t v = row[strip];                                                            \
        const gray_vec_t before = (gray_vec_t)(strip > 0 ? row[strip - 1].sf : v.s0);               \
        const gray_vec_t after =                                                                    \
            (gray_vec_t)(strip < GRAY_VECS_PER_ROW - 1 ? row[strip + 1].s0 : v.sf);                 \
        const gray_taps_t t = {FCL_SHUFFLE2(uint16, before, v, 0, 16, 17, 18, 19, 20, 21, 22, 23,   \
                                            24, 25, 26, 27, 28, 29, 30),                            \
                               v,                                                                   \
                               FCL_SHUFFLE2(uint16, v, after, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11,    \
                                            12, 13, 14, 15, 16)};                                   \
        return t;                                                                                   \
    }

GRAY_TAPS_FUNCTION(gray_taps, __global)
GRAY_TAPS_FUNCTION(gray_taps_local, __local)

/* lanes across the strips, and rows of the band each lane sweeps down its strips (foveacl.h's
 * work-item shape: one lane, every strip and all 128 rows; 128 lanes, one strip and 8 rows) */
#define GRAY_STRIP_LANES FCL_SHARING_LANES(GRAY_VECS_PER_ROW)
#define GRAY_BAND_ROWS (FOVEA_SIZE * GRAY_STRIP_LANES / FCL_LANES)

/*
 * Applies PE to one fovea: SRC and DST point at its first gray vector, TAPS is gray_taps (global
 * memory) or gray_taps_local (the fused interpreter's slots).  Lane FCL_LANE() sweeps its band of
 * rows down its strips; the window starts from the row above the band.  A statement.
 */
#define GRAY_WINDOW_SWEEP(TAPS, SRC, DST, PE, IMM)                                                  \
    {                                                                                               \
        const int fcl_y0 = FCL_LANE() / GRAY_STRIP_LANES * GRAY_BAND_ROWS;                          \
        FCL_PIPELINE                                                                                \
        for (int fcl_strip = FCL_LANE() % GRAY_STRIP_LANES; fcl_strip < GRAY_VECS_PER_ROW;          \
             fcl_strip += GRAY_STRIP_LANES) {                                                       \
            gray_taps_t fcl_up = TAPS((SRC) + FCL_MAX(fcl_y0 - 1, 0) * GRAY_VECS_PER_ROW, fcl_strip); \
            gray_taps_t fcl_mid = TAPS((SRC) + fcl_y0 * GRAY_VECS_PER_ROW, fcl_strip);              \
            FCL_PIPELINE                                                                            \
            for (int fcl_y = fcl_y0; fcl_y < fcl_y0 + GRAY_BAND_ROWS; ++fcl_y) {                    \
                const int fcl_below = FCL_MIN(fcl_y + 1, FOVEA_SIZE - 1);                           \
                const gray_taps_t fcl_down =                                                        \
                    TAPS((SRC) + fcl_below * GRAY_VECS_PER_ROW, fcl_strip);                         \
                const gray_window_t fcl_win = {fcl_up.w,   fcl_up.c,   fcl_up.e,                    \
                                               fcl_mid.w,  fcl_mid.c,  fcl_mid.e,                   \
                                               fcl_down.w, fcl_down.c, fcl_down.e};                 \
                (DST)[fcl_y * GRAY_VECS_PER_ROW + fcl_strip] = PE(fcl_win, (IMM));                  \
                fcl_up = fcl_mid;                                                                   \
                fcl_mid = fcl_down;                                                                 \
            }                                                                                       \
        }                                                                                           \
    }


#endif /* FOVEACL_GRAY_WINDOW3X3_H */
