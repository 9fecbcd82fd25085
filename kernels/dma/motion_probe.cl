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
 */
#include "preproc/frame.h"

#define MOTION_R FCL_MOTION_PATCH_RADIUS
#define MOTION_S FCL_MOTION_SEARCH
#define MOTION_SHIFTS ((2 * MOTION_S + 1) * (2 * MOTION_S + 1))

inline int motion_pixel(__global const uchar *frame, const int width, const int height,
                        const int pitch, const int x, const int y) {
    return (int)frame[FCL_CLAMP(y, 0, height - 1) * pitch + FCL_CLAMP(x, 0, width - 1)];
}

/* the parabola's vertex offset through SAD values a (at -1), b (at 0) and c (at +1) */
inline float motion_vertex(const uint a, const uint b, const uint c) {
    const float denominator = (float)a - 2.0f * (float)b + (float)c;
    return denominator > 0.0f ? 0.5f * ((float)a - (float)c) / denominator : 0.0f;
}

FCL_FOVEA_KERNEL void dma_motion_probe(__global const uchar *restrict now,
                                       __global const uchar *restrict before,
                                       __global const float4 *restrict probes,
                                       __global float4 *restrict out, const int width,
                                       const int height, const int pitch, const int prior_x,
                                       const int prior_y) {
    /* the SAD of every shift, indexed by the shift: local memory (one work-item per group) */
    __local uint sads[MOTION_SHIFTS];
    const float4 probe = probes[get_group_id(0)];
    const int cx = (int)floor(probe.x + 0.5f), cy = (int)floor(probe.y + 0.5f);
    const float excluded = probe.z * probe.z;
    uint pixels = 0u, best = 0xFFFFFFFFu, total = 0u;
    int best_index = 0;
    FCL_PIPELINE
    for (int index = 0; index < MOTION_SHIFTS; ++index) {
        const int sx = prior_x + index % (2 * MOTION_S + 1) - MOTION_S;
        const int sy = prior_y + index / (2 * MOTION_S + 1) - MOTION_S;
        uint sad = 0u, counted = 0u;
        for (int v = -MOTION_R; v <= MOTION_R; ++v) {
            FCL_UNROLL
            for (int u = -MOTION_R; u <= MOTION_R; ++u) {
                if ((float)(u * u + v * v) <= excluded) continue;
                const int a = motion_pixel(now, width, height, pitch, cx + u, cy + v);
                const int b = motion_pixel(before, width, height, pitch, cx + u - sx, cy + v - sy);
                sad += (uint)abs(a - b);
                ++counted;
            }
        }
        sads[index] = sad;
        total += sad;
        pixels = counted;
        if (sad < best) {
            best = sad;
            best_index = index;
        }
    }
    const int side = 2 * MOTION_S + 1;
    const int bx = best_index % side, by = best_index / side;
    float dx = (float)(prior_x + bx - MOTION_S), dy = (float)(prior_y + by - MOTION_S);
    if (bx > 0 && bx < side - 1)
        dx += motion_vertex(sads[best_index - 1], best, sads[best_index + 1]);
    if (by > 0 && by < side - 1)
        dy += motion_vertex(sads[best_index - side], best, sads[best_index + side]);
    const float count = (float)FCL_MAX(pixels, 1u);
    out[get_group_id(0)] =
        (float4)(dx, dy, (float)best / count, (float)total / (count * (float)MOTION_SHIFTS));
}
