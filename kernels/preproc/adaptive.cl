/*
 * Full-frame preprocessor PE "adaptive threshold": the FPGA preprocessor's own binarisation, the
 * pixel against the mean of its BLOCK x BLOCK neighbourhood (BLOCK = 3, 5 or 7, a build option).
 *   mean      = round(sum / BLOCK^2), halves up, as OpenCV's normalised uint8 box filter
 *   candidate = pixel > mean - delta             (polarity 0: THRESH_BINARY)
 *             = pixel <= mean - delta            (polarity 1: THRESH_BINARY_INV, dark objects)
 *   delta     = ceil(C) for polarity 0, floor(C) for polarity 1, as OpenCV rounds it (host)
 * Reference: cv2.adaptiveThreshold(frame, 1, cv2.ADAPTIVE_THRESH_MEAN_C, THRESH_BINARY[_INV],
 * BLOCK, C).  Output: the packed candidates of preproc/frame.h (tile counts and moments, then the
 * bit mask), as preproc_candidates (preproc/contrast.cl).
 * Border: replicate (see preproc/frame.h).  Work-group: (1, 1, 1), one band of 32 rows.
 */
#include "preproc/frame.h"

#ifndef ADAPTIVE_BLOCK
#define ADAPTIVE_BLOCK 7
#endif
#define ADAPTIVE_R (ADAPTIVE_BLOCK / 2)
#define ADAPTIVE_N (ADAPTIVE_BLOCK * ADAPTIVE_BLOCK)

/* a row's sum over the BLOCK taps centred on each pixel */
inline short16 block_row_sum(const strip_taps_t *t) {
    short16 h = 0;
    FCL_UNROLL
    for (int dx = RADIUS - ADAPTIVE_R; dx <= RADIUS + ADAPTIVE_R; ++dx) h += t->d[dx];
    return h;
}

/* the lanes of strip (x0, y) whose pixel is above mean - delta (polarity 0) or not (polarity 1) */
inline int16 adaptive_lanes(__global const uchar *frame, const short16 total, const int delta,
                            const int polarity, const int x0, const int y, const int width,
                            const int height, const int pitch) {
    const short16 pixel = strip_u8(frame + FCL_MIN(y, height - 1) * pitch, x0, width);
    const short16 mean = (total * (short16)(2) + (short16)(ADAPTIVE_N)) / (short16)(2 * ADAPTIVE_N);
    const short16 above = pixel > mean - (short16)((short)delta);
    return FCL_CONVERT(polarity ? ~above : above, int16);
}

FCL_FOVEA_KERNEL void preproc_adaptive(__global const uchar *restrict frame,
                                       __global uint *restrict found, const int delta,
                                       const int polarity, const int width, const int height,
                                       const int pitch) {
    BAND_THRESHOLD_SWEEP(short16, ADAPTIVE_R, frame, block_row_sum,
                         adaptive_lanes(frame, total, delta, polarity, x0, y, width, height, pitch))
}
