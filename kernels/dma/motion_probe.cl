/*
 * Background-motion probe: how the background around a candidate moved between an earlier frame
 * and this one.  The frame memory holds several frames (paper section 5.2: "several input frames
 * can be saved for further analysis"); this unit reads two of them, as the fovea DMA reads one.
 * A fragment of a cloud moves with its cloud; an aircraft on a collision course holds its
 * bearing, so it moves against a drifting cloud behind it.  Camera rotation moves both alike.
 *
 * One probe = (x, y, exclusion radius r, unused), in frame pixels.  The background is the square
 * of (2R + 1)^2 pixels around (round(x), round(y)), R = FCL_MOTION_PATCH_RADIUS, less the disk of
 * radius r around its centre (the object itself).  For every shift s = prior + e, e in [-S, S]^2,
 * S = FCL_MOTION_SEARCH and prior the expected displacement (the camera's motion, from the host),
 * it is compared with the earlier frame by the sum of absolute differences
 *     SAD(s) = sum over background pixels p of |now(p) - before(p - s)|     (integers, exact)
 * and the best shift is the smallest SAD (ties: the first in scan order, sy then sx from -S).
 * Each axis is refined by the parabola through the best SAD and its two neighbours on that axis:
 *     offset = 0.5 * (SAD(-1) - SAD(+1)) / (SAD(-1) - 2 SAD(0) + SAD(+1)),  0 when the
 *     denominator is not positive or the best shift is at the search border (so displacements
 *     beyond prior +- (S - 0.5) read as prior +- S),
 * in float32, each operation rounded (FP_CONTRACT OFF), so a NumPy float32 reference is
 * bit-identical.  Output per probe:
 *   out.x, out.y = the background's displacement from the earlier frame to this one, pixels
 *   out.z = the best SAD per background pixel
 *   out.w = the mean SAD per background pixel over every shift (flat sky: close to out.z;
 *           textured background: much larger, so the motion is well defined)
 * Both frames are uint8 with one row pitch (preproc/frame.h).  Border rule: replicate
 * (coordinates clamped to the frame).  Work-group: (1, 1, 1), one probe; fixed loop bounds.
 *
 * Line buffers, as an FPGA's window buffer: the probe's (2R + 1)^2 square of this frame, with its
 * mask of background pixels, and the (2R + 2S + 1)^2 square of the earlier frame that every shift
 * reads, are read once, clamped, into local memory, in 16-pixel strips (rows padded to whole
 * strips, the padding masked out).  Each shift's SAD is then 2R + 1 rows of two strips, |a - b|
 * masked and summed in ushort lanes (at most 2 (2R + 1) x 255 a lane), with no clamp in the loop.
 */
#include "preproc/frame.h"

#define MOTION_R FCL_MOTION_PATCH_RADIUS
#define MOTION_S FCL_MOTION_SEARCH
#define MOTION_SIDE (2 * MOTION_S + 1)
#define MOTION_SHIFTS (MOTION_SIDE * MOTION_SIDE)
#define MOTION_PATCH (2 * MOTION_R + 1)              /* the square's side */
#define MOTION_WINDOW (MOTION_PATCH + 2 * MOTION_S)  /* the earlier frame's square's side */
#define MOTION_PATCH_STRIPS 2 /* a patch row: two strips (motion_sad and the fill read two) */
#define MOTION_WINDOW_STRIPS (MOTION_PATCH_STRIPS + 1) /* and the search's reach past them */
#define MOTION_PATCH_PITCH (MOTION_PATCH_STRIPS * STRIP)
#define MOTION_WINDOW_PITCH (MOTION_WINDOW_STRIPS * STRIP)

#if MOTION_PATCH > MOTION_PATCH_PITCH || 2 * MOTION_S > STRIP
#error "the motion probe's square or search does not fit its line buffers"
#endif

/* 16 pixels of row Y from column X, coordinates clamped to the frame (the replicate border) */
inline uchar16 motion_strip(__global const uchar *frame, const int width, const int height,
                            const int pitch, const int x, const int y) {
    __global const uchar *row = frame + FCL_CLAMP(y, 0, height - 1) * pitch;
    if (x >= 0 && x + STRIP <= width) return *(__global const bytes16_unaligned_t *)(row + x);
    uchar16 v;
    __private uchar *lanes = (__private uchar *)&v;
    FCL_UNROLL
    for (int i = 0; i < STRIP; ++i) lanes[i] = row[FCL_CLAMP(x + i, 0, width - 1)];
    return v;
}

/* the background lanes (0xFF) of the patch strip at column I0 of patch row V: inside the square,
 * outside the disk of squared radius EXCLUDED */
inline int16 motion_kept(const int i0, const int v, const float excluded) {
    const int16 i = STRIP_LANES_INT + (int16)(i0);
    const int16 u = i - (int16)(MOTION_R), w = (int16)(v - MOTION_R);
    return (FCL_CONVERT(u * u + w * w, float16) > (float16)(excluded)) &
           (i < (int16)(MOTION_PATCH));
}

/* the parabola's vertex offset through SAD values a (at -1), b (at 0) and c (at +1) */
inline float motion_vertex(const uint a, const uint b, const uint c) {
    const float denominator = (float)a - 2.0f * (float)b + (float)c;
    return denominator > 0.0f ? 0.5f * ((float)a - (float)c) / denominator : 0.0f;
}

/* a strip of |a - b| masked by M */
#define MOTION_DIFF(A, B, M)                                                                        \
    FCL_CONVERT((max((A), (B)) - min((A), (B))) & (M), ushort16)
#define MOTION_LOAD(P) (*(__local const bytes16_unaligned_t *)(P))

/* the SAD of the background for the shift whose strips start at column OX, row OY of WINDOW */
inline uint motion_sad(__local const uchar *patch, __local const uchar *mask,
                       __local const uchar *window, const int ox, const int oy) {
    ushort16 lanes = (ushort16)(0);
    FCL_PIPELINE
    for (int v = 0; v < MOTION_PATCH; ++v) {
        __local const uchar *a = patch + v * MOTION_PATCH_PITCH;
        __local const uchar *m = mask + v * MOTION_PATCH_PITCH;
        __local const uchar *b = window + (v + oy) * MOTION_WINDOW_PITCH + ox;
        lanes += MOTION_DIFF(MOTION_LOAD(a), MOTION_LOAD(b), MOTION_LOAD(m));
        lanes += MOTION_DIFF(MOTION_LOAD(a + STRIP), MOTION_LOAD(b + STRIP), MOTION_LOAD(m + STRIP));
    }
    return (uint)fcl_sum_lanes16(FCL_CONVERT(lanes, int16));
}

FCL_FOVEA_KERNEL void dma_motion_probe(__global const uchar *restrict now,
                                       __global const uchar *restrict before,
                                       __global const float4 *restrict probes,
                                       __global float4 *restrict out, const int width,
                                       const int height, const int pitch, const int prior_x,
                                       const int prior_y) {
    __local uchar16 patch[MOTION_PATCH * MOTION_PATCH_STRIPS];    /* this frame's square */
    __local uchar16 mask[MOTION_PATCH * MOTION_PATCH_STRIPS];     /* 0xFF: a background pixel */
    __local uchar16 window[MOTION_WINDOW * MOTION_WINDOW_STRIPS]; /* the earlier frame's square */
    __local uint sads[MOTION_SHIFTS];         /* the SAD of every shift, indexed by the shift */
    const float4 probe = probes[get_group_id(0)];
    const int cx = (int)floor(probe.x + 0.5f), cy = (int)floor(probe.y + 0.5f);
    const float excluded = probe.z * probe.z;
    uint pixels = 0u;
    FCL_PIPELINE
    for (int v = 0; v < MOTION_PATCH; ++v) {
        for (int s = 0; s < MOTION_PATCH_STRIPS; ++s) {
            const int16 kept = motion_kept(s * STRIP, v, excluded);
            const uchar16 lanes = as_uchar16(FCL_CONVERT(kept, char16));
            const uchar16 pixel =
                motion_strip(now, width, height, pitch, cx - MOTION_R + s * STRIP, cy - MOTION_R + v);
            patch[MOTION_PATCH_STRIPS * v + s] = pixel & lanes;
            mask[MOTION_PATCH_STRIPS * v + s] = lanes;
            pixels += FCL_POPCOUNT(fcl_lanes_to_bits(kept));
        }
    }
    /* window pixel (i, j) is the earlier frame's (wx + i, wy + j): for the shift prior + e, patch
     * pixel (u, v) reads it at i = u + R + (S - e_x), j = v + R + (S - e_y) */
    const int wx = cx - prior_x - MOTION_R - MOTION_S, wy = cy - prior_y - MOTION_R - MOTION_S;
    FCL_PIPELINE
    for (int j = 0; j < MOTION_WINDOW; ++j) {
        __local uchar16 *row = window + MOTION_WINDOW_STRIPS * j;
        row[0] = motion_strip(before, width, height, pitch, wx, wy + j);
        row[1] = motion_strip(before, width, height, pitch, wx + STRIP, wy + j);
        row[2] = (uchar16)(0); /* read by the widest shifts, always masked out */
    }
    __local const uchar *patch_bytes = (__local const uchar *)patch;
    __local const uchar *mask_bytes = (__local const uchar *)mask;
    __local const uchar *window_bytes = (__local const uchar *)window;
    uint best = 0xFFFFFFFFu, total = 0u;
    int best_index = 0;
    FCL_PIPELINE
    for (int index = 0; index < MOTION_SHIFTS; ++index) {
        /* shift e = (index % side - S, index / side - S): window offset S - e on each axis */
        const int ox = MOTION_S - (index % MOTION_SIDE - MOTION_S);
        const int oy = MOTION_S - (index / MOTION_SIDE - MOTION_S);
        const uint sad = motion_sad(patch_bytes, mask_bytes, window_bytes, ox, oy);
        sads[index] = sad;
        total += sad;
        if (sad < best) {
            best = sad;
            best_index = index;
        }
    }
    const int bx = best_index % MOTION_SIDE, by = best_index / MOTION_SIDE;
    float dx = (float)(prior_x + bx - MOTION_S), dy = (float)(prior_y + by - MOTION_S);
    if (bx > 0 && bx < MOTION_SIDE - 1)
        dx += motion_vertex(sads[best_index - 1], best, sads[best_index + 1]);
    if (by > 0 && by < MOTION_SIDE - 1)
        dy += motion_vertex(sads[best_index - MOTION_SIDE], best, sads[best_index + MOTION_SIDE]);
    const float count = (float)FCL_MAX(pixels, 1u);
    out[get_group_id(0)] =
        (float4)(dx, dy, (float)best / count, (float)total / (count * (float)MOTION_SHIFTS));
}
