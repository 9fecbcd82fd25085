/*
 * Full-frame preprocessor PE "candidates": edge density, space-variant threshold and tile counts,
 * in one sweep over the contrast plane.
 *   density  S(x, y) = sum of |C| over the 7 x 7 window (the local mean of absolute contrast, x 49)
 *   threshold T(x, y) = a * (S(x, y) / 49) + g   (float32, in this order)
 *   candidate        = C(x, y) > T(x, y), and (x, y) inside the real frame
 * Outputs: the candidate mask, one bit a pixel (16 columns per ushort, bit i = column x0 + i), and
 * the white-pixel count of every 32 x 32 tile (tile_counts[band * tiles_x + tile]).
 * Reference: S = cv2.boxFilter(|C|, -1, (7, 7), normalize=False, borderType=BORDER_REPLICATE);
 * NumPy float32 for T and the comparison; tile sums by reshaping.
 * Border: replicate (see preproc/frame.h).  Work-group: (1, 1, 1), one band of 32 rows.
 */
#include "preproc/frame.h"

inline int16 abs_sum7(const strip_taps_t *t) {
    int16 sum = 0;
    FCL_UNROLL
    for (int dx = 0; dx < 2 * RADIUS + 1; ++dx) {
        const short16 v = t->d[dx];
        sum += FCL_CONVERT((v ^ (v >> 15)) - (v >> 15), int16); /* |v|, exact for int16 >= -32767 */
    }
    return sum;
}

FCL_FOVEA_KERNEL void preproc_candidates(__global const short *restrict contrast,
                                         __global ushort *restrict mask,
                                         __global uint *restrict tile_counts, const float a,
                                         const float g, const int width, const int height,
                                         const int pitch) {
    const int band = (int)get_group_id(0);
    const int y0 = band * BAND_ROWS;
    const int strips = pitch / STRIP, tiles_x = pitch / FCL_TILE;
    uint tile_count = 0;
    FCL_PIPELINE
    for (int x0 = 0; x0 < pitch; x0 += STRIP) {
        /* horizontal sums of the last seven rows, oldest first, and their total */
        int16 h0 = 0, h1 = 0, h2 = 0, h3 = 0, h4 = 0, h5 = 0, h6 = 0, total = 0;
        FCL_PIPELINE
        for (int r = y0 - 2 * RADIUS; r < y0 + BAND_ROWS + RADIUS; ++r) {
            __global const short *row = contrast + FCL_CLAMP(r, 0, height - 1) * pitch;
            strip_taps_t taps;
            strip_taps(strip_s16(row, x0 - STRIP, width), strip_s16(row, x0, width),
                       strip_s16(row, x0 + STRIP, width), &taps);
            const int16 h = abs_sum7(&taps);
            total += h - h0;
            WINDOW7_PUSH(h0, h1, h2, h3, h4, h5, h6, h)
            const int y = r - RADIUS; /* the window now covers rows y-3 .. y+3 */
            if (y < y0) continue;
            const short16 c = *(__global const short16 *)(contrast + y * pitch + x0);
            const float16 level = a * (FCL_CONVERT(total, float16) / 49.0f) + g;
            const int16 white = (FCL_CONVERT(c, float16) > level) &
                                FCL_CONVERT(strip_inside(x0, y, width, height), int16);
            store_candidates(mask, y * strips + x0 / STRIP, white, &tile_count);
        }
        flush_tile(tile_counts, band, tiles_x, x0, &tile_count);
    }
}
