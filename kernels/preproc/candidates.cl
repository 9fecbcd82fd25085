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

/* a row's sum of |C| over the seven taps centred on each pixel */
inline int16 abs_sum7(const strip_taps_t *t) {
    int16 sum = 0;
    FCL_UNROLL
    for (int dx = 0; dx < 2 * RADIUS + 1; ++dx) {
        const short16 v = t->d[dx];
        sum += FCL_CONVERT((v ^ (v >> 15)) - (v >> 15), int16); /* |v|, exact for int16 >= -32767 */
    }
    return sum;
}

/* the lanes of strip (x0, y) whose contrast C is above T = a * (S / 49) + g */
inline int16 density_lanes(__global const short *contrast, const int16 total, const float a,
                           const float g, const int x0, const int y, const int pitch) {
    const short16 c = *(__global const short16 *)(contrast + y * pitch + x0);
    const float16 level = a * (FCL_CONVERT(total, float16) / 49.0f) + g;
    return FCL_CONVERT(c, float16) > level;
}

FCL_FOVEA_KERNEL void preproc_candidates(__global const short *restrict contrast,
                                         __global ushort *restrict mask,
                                         __global uint *restrict tile_counts, const float a,
                                         const float g, const int width, const int height,
                                         const int pitch) {
    BAND_THRESHOLD_SWEEP(int16, RADIUS, contrast, row_taps_s16, abs_sum7,
                         density_lanes(contrast, total, a, g, x0, y, pitch))
}
