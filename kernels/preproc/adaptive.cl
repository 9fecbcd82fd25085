/*
 * Full-frame preprocessor PE "adaptive threshold": the FPGA preprocessor's own binarisation, the
 * pixel against the mean of its BLOCK x BLOCK neighbourhood (BLOCK = 3, 5 or 7, a build option).
 *   mean      = round(sum / BLOCK^2), halves up, as OpenCV's normalised uint8 box filter
 *   candidate = pixel > mean - delta             (polarity 0: THRESH_BINARY)
 *             = pixel <= mean - delta            (polarity 1: THRESH_BINARY_INV, dark objects)
 *   delta     = ceil(C) for polarity 0, floor(C) for polarity 1, as OpenCV rounds it (host)
 * Reference: cv2.adaptiveThreshold(frame, 1, cv2.ADAPTIVE_THRESH_MEAN_C, THRESH_BINARY[_INV],
 * BLOCK, C).  Outputs as preproc/candidates.cl: a bit mask and 32 x 32 tile counts.
 * Border: replicate (see preproc/frame.h).  Work-group: (1, 1, 1), one band of 32 rows.
 */
#include "preproc/frame.h"

#ifndef ADAPTIVE_BLOCK
#define ADAPTIVE_BLOCK 7
#endif
#define ADAPTIVE_R (ADAPTIVE_BLOCK / 2)
#define ADAPTIVE_N (ADAPTIVE_BLOCK * ADAPTIVE_BLOCK)

FCL_FOVEA_KERNEL void preproc_adaptive(__global const uchar *restrict frame,
                                       __global ushort *restrict mask,
                                       __global uint *restrict tile_counts, const int delta,
                                       const int polarity, const int width, const int height,
                                       const int pitch) {
    const int band = (int)get_group_id(0);
    const int y0 = band * BAND_ROWS;
    const int strips = pitch / STRIP, tiles_x = pitch / FCL_TILE;
    uint tile_count = 0;
    FCL_PIPELINE
    for (int x0 = 0; x0 < pitch; x0 += STRIP) {
        short16 h0 = 0, h1 = 0, h2 = 0, h3 = 0, h4 = 0, h5 = 0, h6 = 0, total = 0;
        FCL_PIPELINE
        for (int r = y0 - 2 * ADAPTIVE_R; r < y0 + BAND_ROWS + ADAPTIVE_R; ++r) {
            __global const uchar *row = frame + FCL_CLAMP(r, 0, height - 1) * pitch;
            strip_taps_t taps;
            strip_taps(strip_u8(row, x0 - STRIP, width), strip_u8(row, x0, width),
                       strip_u8(row, x0 + STRIP, width), &taps);
            short16 h = 0;
            FCL_UNROLL
            for (int dx = RADIUS - ADAPTIVE_R; dx <= RADIUS + ADAPTIVE_R; ++dx) h += taps.d[dx];
            /* a window of ADAPTIVE_BLOCK rows: the oldest leaves from position 7 - BLOCK */
            const short16 leaving = ADAPTIVE_BLOCK == 7 ? h0 : ADAPTIVE_BLOCK == 5 ? h2 : h4;
            total += h - leaving;
            WINDOW7_PUSH(h0, h1, h2, h3, h4, h5, h6, h)
            const int y = r - ADAPTIVE_R;
            if (y < y0) continue;
            const short16 pixel = strip_u8(frame + FCL_MIN(y, height - 1) * pitch, x0, width);
            const short16 mean =
                (total * (short16)(2) + (short16)(ADAPTIVE_N)) / (short16)(2 * ADAPTIVE_N);
            const short16 above = pixel > mean - (short16)((short)delta);
            const short16 white = (polarity ? ~above : above) & strip_inside(x0, y, width, height);
            store_candidates(mask, y * strips + x0 / STRIP, FCL_CONVERT(white, int16), &tile_count);
        }
        flush_tile(tile_counts, band, tiles_x, x0, &tile_count);
    }
}
