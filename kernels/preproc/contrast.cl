/*
 * Full-frame preprocessor PEs "contrast enhancement" and "candidates", over the uint8 frame.
 *
 * preproc_contrast: the 7 x 7 zero-sum contrast mask K (preproc/contrast.h) into an int16 plane.
 *   Reference: cv2.filter2D(frame, cv2.CV_16S, K, borderType=cv2.BORDER_REPLICATE).
 * preproc_candidates: contrast, edge density, space-variant threshold and tile statistics fused in
 *   one sweep; the contrast stays in strip-sized line buffers and never goes to memory.
 *     density   S(x, y) = sum of |C| over the 7 x 7 window (the local mean of absolute contrast, x 49)
 *     threshold T(x, y) = a * (S(x, y) / 49) + g   (float32, in this order)
 *     candidate         = C(x, y) > T(x, y), and (x, y) inside the real frame; with
 *                         FCL_BOTH_POLARITIES=1, |C(x, y)| > T(x, y): bright objects too
 *   Output: the packed candidates of preproc/frame.h (tile counts and moments, then the bit mask).
 *   Reference: S = cv2.boxFilter(|C|, -1, (7, 7), normalize=False, borderType=BORDER_REPLICATE)
 *   of the contrast plane C; NumPy float32 for T and the comparison; tile sums by reshaping.
 *   The centre-surround mask answers a dark object positively (the paper's dark aircraft on a
 *   bright sky); a sunlit one, brighter than its surround, negatively.
 *
 * The candidates sweep, strip by strip, one strip ahead: the contrast rows y0 - 3 .. y0 + 34 of
 * strip i + 1 (CONTRAST_SWEEP), with their vertical 7-sums of |C| (running sums, int32 lanes:
 * |C| <= 32640, S <= 49 x 32640; each step adds the int16 difference of the row joining and the
 * row leaving), then for strip i the horizontal 7-sums of those column sums across strips i - 1,
 * i, i + 1 and the threshold.  The density's border replicates the contrast
 * plane: its rows are clamped to the frame, and columns past W - 1 take the column sums of W - 1.
 * A strip row whose contrast is nowhere above floor(g) has no candidate when a >= 0 (see
 * contrast_bound) and skips the threshold's arithmetic; the result is the same bit for bit.
 * Fixed trip counts: pitch / 16 strips, each of 44 input rows, 38 contrast rows and 32 outputs.
 * Border: replicate (see preproc/frame.h).  Work-group: (1, 1, 1), one band of 32 rows.
 */
#include "preproc/contrast.h"

#ifndef FCL_BOTH_POLARITIES
#define FCL_BOTH_POLARITIES 0 /* 0: dark objects only (the paper); 1: either polarity */
#endif

FCL_FOVEA_KERNEL void preproc_contrast(__global const uchar *restrict frame,
                                       __global short *restrict contrast, const int width,
                                       const int height, const int pitch) {
    const int y0 = (int)get_group_id(0) * BAND_ROWS;
    FCL_PIPELINE
    for (int x0 = 0; x0 < pitch; x0 += STRIP) {
        CONTRAST_SWEEP(clamped_row_taps, frame, x0, y0 - RADIUS, width, height, pitch,
                       if (j >= RADIUS && j < RADIUS + BAND_ROWS)
                           *(__global short16 *)(contrast + (y0 - RADIUS + j) * pitch + x0) = c;)
    }
}

/* |c|, exact for c >= -32767 (contrast: >= -32640) */
inline short16 abs_short(const short16 c) {
    return (c ^ (c >> 15)) - (c >> 15);
}

/* the contrast a candidate is thresholded on: C, or |C| for objects of either polarity */
inline short16 candidate_contrast(const short16 c) {
#if FCL_BOTH_POLARITIES
    return abs_short(c);
#else
    return c;
#endif
}

/* |c| widened to int32 lanes */
inline int16 abs_wide(const short16 c) {
    return FCL_CONVERT(abs_short(c), int16);
}

/* the row of a band's contrast line buffer (rows y0 - 3 .. y0 + 34) that holds frame row R,
 * clamped to the frame (the replicate border of the contrast plane) */
#define CONTRAST_ROW_OF(R, Y0, HEIGHT) (FCL_CLAMP((R), 0, (HEIGHT)-1) - ((Y0)-RADIUS))

/* the vertical 7-sums of |C| for the band's rows, from a strip's contrast line buffer: a running
 * sum, each row in once and out once */
inline void density_columns(const short16 *contrast, const int y0, const int height, int16 *sums) {
    int16 total = 0;
    FCL_PIPELINE
    for (int r = y0 - RADIUS; r < y0 + RADIUS; ++r)
        total += abs_wide(contrast[CONTRAST_ROW_OF(r, y0, height)]);
    FCL_PIPELINE
    for (int j = 0; j < BAND_ROWS; ++j) {
        total += abs_wide(contrast[CONTRAST_ROW_OF(y0 + j + RADIUS, y0, height)]);
        sums[j] = total;
        total -= abs_wide(contrast[CONTRAST_ROW_OF(y0 + j - RADIUS, y0, height)]);
    }
}

/* TO = FROM, with the lanes in BEYOND replaced by lane LANE of FROM (the replicate border) */
inline void replicate_lane(const int16 *from, int16 *to, const int lane, const int16 beyond) {
    FCL_PIPELINE
    for (int j = 0; j < BAND_ROWS; ++j)
        to[j] = (from[j] & ~beyond) | (shuffle(from[j], (uint16)(lane)) & beyond);
}

/* in the column sums of the strip at X0, the lanes past column W - 1 take the sums of W - 1 */
inline void replicate_last_column(int16 *sums, const int x0, const int width) {
    if (x0 + STRIP > width)
        replicate_lane(sums, sums, width - 1 - x0, STRIP_LANES_INT >= (int16)(width - x0));
}

/*
 * One step of the running column sums, LOW and HIGH (int8: lanes 0..7 and 8..15), by CHANGE, the
 * int16 difference of |C| of the row joining and the row leaving.  Kept in 256-bit halves: on
 * SIMD CPUs whose 512-bit operations take over a vector port, the whole sweep would run on fewer.
 */
#define RUNNING_SUMS_STEP(LOW, HIGH, CHANGE)                                                        \
    {                                                                                               \
        const short16 fcl_change = (CHANGE);                                                        \
        LOW += FCL_CONVERT(FCL_SHUFFLE2(ushort8, fcl_change, fcl_change, 0, 1, 2, 3, 4, 5, 6, 7),   \
                           int8);                                                                   \
        HIGH += FCL_CONVERT(                                                                        \
            FCL_SHUFFLE2(ushort8, fcl_change, fcl_change, 8, 9, 10, 11, 12, 13, 14, 15), int8);     \
    }

/*
 * The contrast line buffer of the strip at X0 (rows y0 - 3 .. y0 + 34) and its column sums.  For
 * an interior strip of a band whose input rows y0 - 6 .. y0 + 37 all lie inside the frame (all
 * but the bands and strips at the frame's edges) the running sums follow the contrast rows as
 * they complete, and each pair of 256-bit halves is stored as the int16 row of sums it is;
 * elsewhere the sums are formed after, over clamped rows.
 */
inline void strip_contrast(__global const uchar *frame, const int x0, const int y0,
                           const int width, const int height, const int pitch, short16 *contrast,
                           int16 *sums) {
    if (y0 >= 2 * RADIUS && y0 + BAND_ROWS + 2 * RADIUS <= height && INTERIOR_STRIP(x0, width)) {
        int8 low = 0, high = 0; /* the running sums of lanes 0..7 and 8..15 */
        CONTRAST_SWEEP(inner_row_taps, frame, x0, y0 - RADIUS, width, height, pitch,
                       contrast[j] = c;
                       const short16 leaving =
                           j > 2 * RADIUS ? contrast[j - 2 * RADIUS - 1] : (short16)(0);
                       RUNNING_SUMS_STEP(low, high, abs_short(c) - abs_short(leaving));
                       if (j >= 2 * RADIUS) {
                           __private int8 *halves = (__private int8 *)&sums[j - 2 * RADIUS];
                           halves[0] = low;
                           halves[1] = high;
                       })
    } else {
        CONTRAST_SWEEP(clamped_row_taps, frame, x0, y0 - RADIUS, width, height, pitch,
                       contrast[j] = c;)
        density_columns(contrast, y0, height, sums);
    }
    replicate_last_column(sums, x0, width);
}

/* whether any lane of a comparison result (-1 / 0) is set */
inline bool any_lane(const short16 lanes) {
    ulong4 v = as_ulong4(lanes);
    v |= FCL_SHUFFLE2(ulong4, v, v, 2, 3, 0, 1);
    v |= FCL_SHUFFLE2(ulong4, v, v, 1, 0, 3, 2);
    return v.s0 != 0;
}

/*
 * The lowest contrast that may be a candidate is above BOUND: for a >= 0 the threshold is at least
 * g (every step of a * (S / 49) + g rounds monotonically, and S >= 0), so C <= floor(g) is never a
 * candidate; for any other a (or a NaN) no contrast is ruled out.
 */
inline short16 contrast_bound(const float a, const float g) {
    const float below = floor(g);
    const bool bounded = a >= 0.0f && below >= -32768.0f;
    return (short16)(bounded ? (short)FCL_MIN(below, 32767.0f) : (short)-32768);
}

/* the candidates of the band's rows of the strip at X0, from the column sums of it and the strips
 * beside it, and its contrast line buffer; rows whose contrast is nowhere above BOUND have none */
inline void threshold_strip(const int16 *left, const int16 *centre, const int16 *right,
                            const short16 *contrast, const float a, const float g,
                            const short16 bound, const int x0, const int y0, const int width,
                            const int height, const int pitch, __global ushort *mask,
                            tile_stats_t *stats) {
    FCL_PIPELINE
    for (int j = 0; j < BAND_ROWS; ++j) {
        const short16 c = candidate_contrast(contrast[j + RADIUS]);
        const int word = (y0 + j) * (pitch / STRIP) + x0 / STRIP;
        if (!any_lane(c > bound)) {
            mask[word] = 0;
            continue;
        }
        strip_taps32_t t;
        strip_taps32(left[j], centre[j], right[j], &t);
        const int16 density = t.d[0] + t.d[1] + t.d[2] + t.d[3] + t.d[4] + t.d[5] + t.d[6];
        const float16 level = a * (FCL_CONVERT(density, float16) / 49.0f) + g;
        const int16 white = FCL_CONVERT(c, float16) > level;
        store_candidates(mask, word, j, white & strip_inside(x0, y0 + j, width, height), stats);
    }
}

FCL_FOVEA_KERNEL void preproc_candidates(__global const uchar *restrict frame,
                                         __global uint *restrict found, const float a,
                                         const float g, const int width, const int height,
                                         const int pitch) {
    const int band = (int)get_group_id(0);
    const int y0 = band * BAND_ROWS;
    __global uint *tiles = FOUND_TILES(found, band, pitch);
    __global ushort *mask = FOUND_MASK(found, pitch);
    short16 contrast[2][CONTRAST_ROWS]; /* strips i and i + 1, by parity */
    int16 sums[3][BAND_ROWS];           /* column sums of strips i - 1, i, i + 1, modulo 3 */
    tile_stats_t stats;
    tile_stats_clear(&stats);
    uint column_sum = 0;
    const short16 bound = contrast_bound(a, g);
    strip_contrast(frame, 0, y0, width, height, pitch, contrast[0], sums[0]);
    replicate_lane(sums[0], sums[2], 0, (int16)(-1)); /* strip -1: column 0 replicated */
    FCL_PIPELINE
    for (int i = 0; i < pitch / STRIP; ++i) {
        const int x0 = i * STRIP, x1 = x0 + STRIP;
        int16 *next = sums[(i + 1) % 3];
        if (x1 < width) {
            strip_contrast(frame, x1, y0, width, height, pitch, contrast[(i + 1) % 2], next);
        } else {
            replicate_lane(sums[i % 3], next, STRIP - 1, (int16)(-1)); /* all past column W - 1 */
        }
        if (x0 < width) {
            threshold_strip(sums[(i + 2) % 3], sums[i % 3], next, contrast[i % 2], a, g, bound, x0,
                            y0, width, height, pitch, mask, &stats);
        } else {
            FCL_PIPELINE
            for (int j = 0; j < BAND_ROWS; ++j) mask[(y0 + j) * (pitch / STRIP) + i] = 0;
        }
        flush_tile(tiles, x0, &column_sum, &stats);
    }
}
