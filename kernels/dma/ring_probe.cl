/*
 * Cloud-edge probe, the test of the paper's post-processing (section 4.3): a circle is drawn
 * around a candidate and the standard deviation of the pixel train on its perimeter is computed -
 * high on a cloud boundary (half the circle in sky, half in cloud), low on flat sky or inside a
 * cloud.  The circle is read from the frame memory, as the fovea DMA reads it: around an object
 * near a fovea's border it reaches outside the fovea (the preprocessor's 32-pixel grid places
 * foveas, not the objects), and a fovea's replicated border would hide the cloud beside it.
 *
 * One probe = (x, y, radius, unused), in frame pixels.  For each probe:
 *   out.x = mean of the RING_POINTS pixels on the circle
 *   out.y = their standard deviation (population: divided by RING_POINTS)
 *   out.z = minimum of the 3x3 pixels around the centre  (a dark object's core)
 *   out.w = maximum of the 3x3 pixels around the centre  (a bright object's core)
 * Circle point k is pixel (round(x + r cos(2 pi k / 32)), round(y - r sin(2 pi k / 32))), with
 * round = floor(v + 0.5) and the cos/sin of ring_cos[] below; each product and sum rounded
 * separately (FP_CONTRACT OFF), so a NumPy float32 reference is bit-identical.
 * The frame is uint8 with a row pitch (as the preprocessor's, preproc/frame.h).
 * Border rule: replicate (coordinates clamped to the frame).
 * Work-group: (1, 1, 1), one probe; fixed loop bounds (32 circle points, 3x3 centre).
 */
#include "preproc/frame.h"

#define RING_POINTS FCL_RING_POINTS
#if RING_POINTS % 4
#error "the ring's sines are its cosines a quarter turn on: FCL_RING_POINTS must be a multiple of 4"
#endif

/* cos(2 pi k / N) from the host; sin(2 pi k / N) = cos(2 pi (k + 3N/4) / N) = ring_cos[RING_SIN(k)] */
#define RING_SIN(K) (((K) + RING_POINTS * 3 / 4) % RING_POINTS)
__constant float ring_cos[RING_POINTS] = {FCL_RING_COS};

inline float ring_pixel(__global const uchar *frame, const int width, const int height,
                        const int pitch, const float x, const float y) {
    const int column = FCL_CLAMP((int)floor(x + 0.5f), 0, width - 1);
    const int row = FCL_CLAMP((int)floor(y + 0.5f), 0, height - 1);
    return (float)frame[row * pitch + column];
}

FCL_FOVEA_KERNEL void dma_ring_probe(__global const uchar *restrict frame,
                                     __global const float4 *restrict probes,
                                     __global float4 *restrict out, const int width,
                                     const int height, const int pitch) {
    const float4 probe = probes[get_group_id(0)];
    const float cx = probe.x, cy = probe.y, radius = probe.z;

    float ring[RING_POINTS];
    float sum = 0.0f;
    FCL_UNROLL
    for (int k = 0; k < RING_POINTS; ++k) {
        const float x = cx + radius * ring_cos[k];
        const float y = cy - radius * ring_cos[RING_SIN(k)];
        ring[k] = ring_pixel(frame, width, height, pitch, x, y);
        sum += ring[k];
    }
    const float mean = sum / RING_POINTS;
    float squares = 0.0f;
    FCL_UNROLL
    for (int k = 0; k < RING_POINTS; ++k) {
        const float deviation = ring[k] - mean;
        squares += deviation * deviation;
    }

    float low = INFINITY, high = -INFINITY;
    FCL_UNROLL
    for (int dy = -1; dy <= 1; ++dy) {
        FCL_UNROLL
        for (int dx = -1; dx <= 1; ++dx) {
            const float v = ring_pixel(frame, width, height, pitch, cx + dx, cy + dy);
            low = FCL_MIN(low, v);
            high = FCL_MAX(high, v);
        }
    }
    out[get_group_id(0)] = (float4)(mean, sqrt(squares / RING_POINTS), low, high);
}
