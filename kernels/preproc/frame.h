/*
 * Full-frame preprocessor: the line-buffer sweep over a whole camera frame (Fig. 11 of the paper).
 *
 * A frame is W x H pixels stored with a row pitch that is a multiple of 32; the buffer is padded to
 * a multiple of 32 rows as well, so that 32 x 32 tiles cover it.  One work-item sweeps one band of
 * 32 rows (a row of tiles): strip by strip (16 pixels wide), it streams the band's rows, plus the
 * rows above and below that its windows need, through registers and a few strip-sized line
 * buffers, so every input pixel is read once per strip (the FPGA's line buffers read each pixel
 * once per frame).  The thresholding PEs (contrast.cl, adaptive.cl) write their candidates into
 * one packed output buffer, described at FOUND_TILES below.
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
#define STRIP_LANES_INT ((int16)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15))

/* 16 bytes from any address (a load that may straddle strips): one load, where PoCL's vload16
 * from local memory took 2.6x the time in the motion probe (dma/motion_probe.cl) */
typedef uchar16 __attribute__((aligned(1))) bytes16_unaligned_t;

/*
 * 16 pixels of a row from column X0 (a multiple of 16; may be -16 or beyond the frame), as short16,
 * with the replicate border applied at both ends of the real WIDTH.  Defined for uint8 frames.
 */
inline short16 strip_u8(__global const uchar *row, const int x0, const int width) {
    if (x0 < 0) return (short16)((short)row[0]);
    if (x0 >= width) return (short16)((short)row[width - 1]);
    const short16 v = FCL_CONVERT(*(__global const uchar16 *)(row + x0), short16);
    if (x0 + STRIP <= width) return v;
    const short16 beyond = STRIP_LANES >= (short16)(width - x0); /* -1 past the edge */
    return (v & ~beyond) | ((short16)((short)row[width - 1]) & beyond);
}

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

/* the taps of the strip at X0 of a uint8 row, from the row's strips X0 - 16, X0 and X0 + 16 */
inline void row_taps_u8(__global const uchar *row, const int x0, const int width,
                        strip_taps_t *t) {
    strip_taps(strip_u8(row, x0 - STRIP, width), strip_u8(row, x0, width),
               strip_u8(row, x0 + STRIP, width), t);
}

/* the seven horizontal neighbours of a strip of 32-bit values (int16), as row_taps_u8 */
typedef struct {
    int16 d[2 * RADIUS + 1];
} strip_taps32_t;

inline void strip_taps32(const int16 left, const int16 centre, const int16 right,
                         strip_taps32_t *t) {
    t->d[0] = FCL_SHUFFLE2(uint16, left, centre, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24,
                           25, 26, 27, 28);
    t->d[1] = FCL_SHUFFLE2(uint16, left, centre, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25,
                           26, 27, 28, 29);
    t->d[2] = FCL_SHUFFLE2(uint16, left, centre, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26,
                           27, 28, 29, 30);
    t->d[3] = centre;
    t->d[4] = FCL_SHUFFLE2(uint16, centre, right, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14,
                           15, 16);
    t->d[5] = FCL_SHUFFLE2(uint16, centre, right, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15,
                           16, 17);
    t->d[6] = FCL_SHUFFLE2(uint16, centre, right, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16,
                           17, 18);
}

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
inline int16 strip_inside(const int x0, const int y, const int width, const int height) {
    return (STRIP_LANES_INT < (int16)(width - x0)) & (int16)(y < height ? -1 : 0);
}

/* the sum of the 16 lanes of v */
inline int fcl_sum_lanes16(int16 v) {
    v += FCL_SHUFFLE2(uint16, v, v, 8, 9, 10, 11, 12, 13, 14, 15, 0, 1, 2, 3, 4, 5, 6, 7);
    v += FCL_SHUFFLE2(uint16, v, v, 4, 5, 6, 7, 0, 1, 2, 3, 12, 13, 14, 15, 8, 9, 10, 11);
    v += FCL_SHUFFLE2(uint16, v, v, 2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13);
    v += FCL_SHUFFLE2(uint16, v, v, 1, 0, 3, 2, 5, 4, 7, 6, 9, 8, 11, 10, 13, 12, 15, 14);
    return v.s0;
}

/*
 * The packed output of a thresholding PE, one buffer of uints (one read-back for the host):
 *   FOUND_TILES:  per 32 x 32 tile, band by band, 4 uints: the tile's candidate pixels, the sums of
 *                 their column and of their row inside the tile (0..31 each: the first moments,
 *                 for the candidates' centroids), and 0;
 *   FOUND_MASK:   after them, the candidate mask, one bit a pixel: a ushort for every strip of
 *                 every row (rows x pitch / 16), bit i = column x0 + i.
 */
#define FOUND_TILES(FOUND, BAND, PITCH) ((FOUND) + 4 * (BAND) * ((PITCH) / FCL_TILE))
#define FOUND_MASK(FOUND, PITCH)                                                                    \
    ((__global ushort *)((FOUND) + 4 * (int)get_num_groups(0) * ((PITCH) / FCL_TILE)))

/* the candidates of the strips of one tile so far: count, column and row sums of candidates */
typedef struct {
    int16 columns; /* per lane: minus the candidates in that column of the strip */
    uint count, row_sum;
} tile_stats_t;

inline void tile_stats_clear(tile_stats_t *s) {
    s->columns = (int16)(0);
    s->count = 0;
    s->row_sum = 0;
}

/* one strip row's candidate lanes (-1 / 0), of row ROW of the band, into MASK and the tile stats */
inline void store_candidates(__global ushort *mask, const int word, const int row,
                             const int16 white, tile_stats_t *s) {
    const uint bits = fcl_lanes_to_bits(white);
    const uint count = FCL_POPCOUNT(bits);
    mask[word] = (ushort)bits;
    s->columns += white;
    s->count += count;
    s->row_sum += count * (uint)row;
}

/* after the second strip of a tile (tiles are 2 strips wide), write its stats and start the next;
 * after the first, fold the strip's column counts into the tile's column sum */
inline void flush_tile(__global uint *tiles, const int x0, uint *column_sum, tile_stats_t *s) {
    const int first = x0 % FCL_TILE; /* 0 or STRIP: the strip's first column in its tile */
    *column_sum -= (uint)fcl_sum_lanes16(s->columns * (STRIP_LANES_INT + (int16)(first)));
    s->columns = (int16)(0);
    if (first != FCL_TILE - STRIP) return;
    __global uint *tile = tiles + 4 * (x0 / FCL_TILE);
    tile[0] = s->count;
    tile[1] = *column_sum;
    tile[2] = s->row_sum;
    tile[3] = 0;
    *column_sum = 0;
    tile_stats_clear(s);
}

/*
 * The sweep of a thresholding PE over its band, as the body of a kernel whose parameters include
 * found, width, height and pitch (preproc/adaptive.cl).  Strip by strip, the rows
 * y0 - 2R .. y0 + 31 + R of SOURCE (clamped to the real frame: replicate) each give the SUM_T
 * row sum ROW_SUM(&taps) of their taps (row_taps_u8); total is the sum over the last 2R + 1
 * rows, the window centred on output row y = r - R.  For every y of the band, CANDIDATES, an
 * int16 expression that may use x0, y and total, gives the strip's candidate lanes (-1 / 0);
 * lanes in the padding are cleared, and the lanes go to the packed output.  Fixed trip counts:
 * pitch / 16 strips of BAND_ROWS + 3R rows.
 */
#define BAND_THRESHOLD_SWEEP(SUM_T, R, SOURCE, ROW_SUM, CANDIDATES)                                 \
    const int band = (int)get_group_id(0);                                                          \
    const int y0 = band * BAND_ROWS;                                                                \
    const int strips = pitch / STRIP;                                                               \
    __global uint *tiles = FOUND_TILES(found, band, pitch);                                         \
    __global ushort *mask = FOUND_MASK(found, pitch);                                               \
    tile_stats_t stats;                                                                             \
    tile_stats_clear(&stats);                                                                       \
    uint column_sum = 0;                                                                            \
    FCL_PIPELINE                                                                                    \
    for (int x0 = 0; x0 < pitch; x0 += STRIP) {                                                     \
        /* row sums of the last seven rows, oldest first, and the window's total */                 \
        SUM_T h0 = 0, h1 = 0, h2 = 0, h3 = 0, h4 = 0, h5 = 0, h6 = 0, total = 0;                    \
        FCL_PIPELINE                                                                                \
        for (int r = y0 - 2 * (R); r < y0 + BAND_ROWS + (R); ++r) {                                 \
            strip_taps_t taps;                                                                      \
            row_taps_u8((SOURCE) + FCL_CLAMP(r, 0, height - 1) * pitch, x0, width, &taps);          \
            const SUM_T h = ROW_SUM(&taps);                                                         \
            total += h - WINDOW7_LEAVING(R, h0, h2, h4);                                            \
            WINDOW7_PUSH(h0, h1, h2, h3, h4, h5, h6, h)                                             \
            const int y = r - (R); /* the window now covers rows y - R .. y + R */                  \
            if (y < y0) continue;                                                                   \
            store_candidates(mask, y * strips + x0 / STRIP, y - y0,                                 \
                             (CANDIDATES) & strip_inside(x0, y, width, height), &stats);            \
        }                                                                                           \
        flush_tile(tiles, x0, &column_sum, &stats);                                                 \
    }

#endif /* FOVEACL_PREPROC_FRAME_H */
