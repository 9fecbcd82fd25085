/*
 * Full-frame preprocessor: the line-buffer sweep over a whole camera frame (Fig. 11 of the paper).
 *
 * A frame is W x H pixels stored with a row pitch that is a multiple of 32; the buffer is padded to
 * a multiple of 32 rows as well, so that 32 x 32 tiles cover it.  One work-item sweeps one band of
 * 32 rows (a row of tiles): strip by strip (16 pixels wide), it streams the band's rows, plus the
 * three rows above and below, through a 7-row window held in registers.  The window operator of a
 * kernel is fed one input row at a time and keeps seven partial output rows, so every input pixel
 * is read once per strip (the FPGA's line buffers read each pixel once per frame).
 * The thresholding PEs (candidates.cl, adaptive.cl) share that sweep, BAND_THRESHOLD_SWEEP below,
 * and differ only in what they sum across a row and how they decide a pixel.
 *
 * Border rule: replicate, relative to the real W x H frame: row -1 is row 0, column W is column
 * W - 1 (OpenCV's BORDER_REPLICATE on the unpadded frame).  Padding pixels never become candidates.
 * Work-group: (1, 1, 1), one band.
 */
#ifndef FOVEACL_PREPROC_FRAME_H
#define FOVEACL_PREPROC_FRAME_H

#include "common/foveacl.h"

#define BAND_ROWS FCL_TILE /* one band is a row of tiles: its tile counts are whole */
#define STRIP 16
#define RADIUS 3 /* 7 x 7 windows */

/* lanes 0..15 as a vector, to compare column indices */
#define STRIP_LANES ((short16)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15))

/*
 * 16 pixels of a row from column X0 (a multiple of 16; may be -16 or beyond the frame), as short16,
 * with the replicate border applied at both ends of the real WIDTH.  Defined for uint8 frames and
 * int16 planes.
 */
#define STRIP_FUNCTION(NAME, TYPE, VEC, CONVERT)                                                    \
    inline short16 NAME(__global const TYPE *row, const int x0, const int width) {                 \
        if (x0 < 0) return (short16)((short)row[0]);                                                \
        if (x0 >= width) return (short16)((short)row[width - 1]);                                   \
        const short16 v = CONVERT(*(__global const VEC *)(row + x0));                               \
        if (x0 + STRIP <= width) return v;                                                          \
        const short16 beyond = STRIP_LANES >= (short16)(width - x0); /* -1 past the edge */         \
        return (v & ~beyond) | ((short16)((short)row[width - 1]) & beyond);                         \
    }

#define U8_TO_S16(v) FCL_CONVERT(v, short16)

STRIP_FUNCTION(strip_u8, uchar, uchar16, U8_TO_S16)
STRIP_FUNCTION(strip_s16, short, short16, )

/* the seven horizontal neighbours (dx = -3 .. 3) of a strip, from it and the strips beside it */
typedef struct {
    short16 d[2 * RADIUS + 1];
} strip_taps_t;

inline void strip_taps(const short16 left, const short16 centre, const short16 right,
                       strip_taps_t *t) {
    t->d[0] = FCL_SHUFFLE2(ushort16, left, centre, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24,
                           25, 26, 27, 28);
    t->d[1] = FCL_SHUFFLE2(ushort16, left, centre, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25,
                           26, 27, 28, 29);
    t->d[2] = FCL_SHUFFLE2(ushort16, left, centre, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26,
                           27, 28, 29, 30);
    t->d[3] = centre;
    t->d[4] = FCL_SHUFFLE2(ushort16, centre, right, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14,
                           15, 16);
    t->d[5] = FCL_SHUFFLE2(ushort16, centre, right, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15,
                           16, 17);
    t->d[6] = FCL_SHUFFLE2(ushort16, centre, right, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16,
                           17, 18);
}

/* the taps of the strip at X0 of a row, from the row's strips X0 - 16, X0 and X0 + 16 */
#define ROW_TAPS_FUNCTION(NAME, TYPE, STRIP_OF)                                                     \
    inline void NAME(__global const TYPE *row, const int x0, const int width, strip_taps_t *t) {    \
        strip_taps(STRIP_OF(row, x0 - STRIP, width), STRIP_OF(row, x0, width),                      \
                   STRIP_OF(row, x0 + STRIP, width), t);                                            \
    }

ROW_TAPS_FUNCTION(row_taps_u8, uchar, strip_u8)
ROW_TAPS_FUNCTION(row_taps_s16, short, strip_s16)

/* slide a 7-row window of per-row values: W0 (the oldest) leaves, ROW joins as the newest */
#define WINDOW7_PUSH(W0, W1, W2, W3, W4, W5, W6, ROW)                                               \
    {                                                                                               \
        W0 = W1;                                                                                    \
        W1 = W2;                                                                                    \
        W2 = W3;                                                                                    \
        W3 = W4;                                                                                    \
        W4 = W5;                                                                                    \
        W5 = W6;                                                                                    \
        W6 = (ROW);                                                                                 \
    }

/* the oldest value of a window of the last 2R + 1 rows (R = 1, 2, 3) in W0 .. W6: W(6 - 2R) */
#define WINDOW7_LEAVING(R, W0, W2, W4) ((R) == 3 ? (W0) : (R) == 2 ? (W2) : (W4))

/* lanes of a strip of row y inside the real frame (-1) or in its padding (0) */
inline short16 strip_inside(const int x0, const int y, const int width, const int height) {
    return (STRIP_LANES < (short16)(width - x0)) & (short16)(y < height ? -1 : 0);
}

/* one strip's candidate lanes (-1 / 0) into the bit mask, counted into the tile's count */
inline void store_candidates(__global ushort *mask, const int word, const int16 white,
                             uint *tile_count) {
    const uint bits = fcl_lanes_to_bits(white);
    mask[word] = (ushort)bits;
    *tile_count += FCL_POPCOUNT(bits);
}

/* after the second strip of a tile, write its count: tiles are 2 strips wide */
inline void flush_tile(__global uint *tile_counts, const int band, const int tiles_x, const int x0,
                       uint *tile_count) {
    if (x0 % FCL_TILE == FCL_TILE - STRIP) {
        tile_counts[band * tiles_x + x0 / FCL_TILE] = *tile_count;
        *tile_count = 0;
    }
}

/*
 * The sweep of a thresholding PE over its band, as the body of a kernel whose parameters include
 * mask, tile_counts, width, height and pitch (preproc/candidates.cl, preproc/adaptive.cl).
 * Strip by strip, the rows y0 - 2R .. y0 + 31 + R of SOURCE (clamped to the real frame: replicate)
 * each give the SUM_T row sum ROW_SUM(&taps) of their taps (ROW_TAPS: row_taps_u8 or
 * row_taps_s16); total is the sum over the last 2R + 1 rows, the window centred on output row
 * y = r - R.  For every y of the band, CANDIDATES, an int16 expression that may use x0, y and
 * total, gives the strip's candidate lanes (-1 / 0); lanes in the padding are cleared, and the
 * lanes go to the bit mask and the tile counts.  Fixed trip counts: pitch / 16 strips of
 * BAND_ROWS + 3R rows.
 */
#define BAND_THRESHOLD_SWEEP(SUM_T, R, SOURCE, ROW_TAPS, ROW_SUM, CANDIDATES)                       \
    const int band = (int)get_group_id(0);                                                          \
    const int y0 = band * BAND_ROWS;                                                                \
    const int strips = pitch / STRIP, tiles_x = pitch / FCL_TILE;                                   \
    uint tile_count = 0;                                                                            \
    FCL_PIPELINE                                                                                    \
    for (int x0 = 0; x0 < pitch; x0 += STRIP) {                                                     \
        /* row sums of the last seven rows, oldest first, and the window's total */                 \
        SUM_T h0 = 0, h1 = 0, h2 = 0, h3 = 0, h4 = 0, h5 = 0, h6 = 0, total = 0;                    \
        FCL_PIPELINE                                                                                \
        for (int r = y0 - 2 * (R); r < y0 + BAND_ROWS + (R); ++r) {                                 \
            strip_taps_t taps;                                                                      \
            ROW_TAPS((SOURCE) + FCL_CLAMP(r, 0, height - 1) * pitch, x0, width, &taps);             \
            const SUM_T h = ROW_SUM(&taps);                                                         \
            total += h - WINDOW7_LEAVING(R, h0, h2, h4);                                            \
            WINDOW7_PUSH(h0, h1, h2, h3, h4, h5, h6, h)                                             \
            const int y = r - (R); /* the window now covers rows y - R .. y + R */                  \
            if (y < y0) continue;                                                                   \
            const int16 inside = FCL_CONVERT(strip_inside(x0, y, width, height), int16);            \
            store_candidates(mask, y * strips + x0 / STRIP, (CANDIDATES) & inside, &tile_count);    \
        }                                                                                           \
        flush_tile(tile_counts, band, tiles_x, x0, &tile_count);                                    \
    }

#endif /* FOVEACL_PREPROC_FRAME_H */
