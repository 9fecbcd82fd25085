/*
 * Fovea DMA: cut the foveas out of a frame into a gray fovea batch, in one launch, without a round
 * trip through the host (paper section 5.3: the DMA engine that fills the fovea BRAMs from DDR).
 *
 * Fovea f has its top-left corner at origins[f] = (x, y), both multiples of 32; its 128 x 128
 * pixels are converted to float32.  A fovea may reach past the right or bottom edge of a frame
 * whose size is not a multiple of 32 (or is smaller than 128): those pixels replicate the frame's
 * last column and row.  The frame is uint8 with a row pitch that is a multiple of 32 (as the
 * preprocessor's, preproc/frame.h).
 * Reference: frame[y:y+128, x:x+128] of the frame padded with cv2.BORDER_REPLICATE.
 * Border: replicate.  Work-group: (1, 1, 1), one fovea.
 */
#include "preproc/frame.h"

FCL_FOVEA_KERNEL void dma_cutout(__global const uchar *restrict frame,
                                 __global const int2 *restrict origins,
                                 __global gray_vec_t *restrict foveas, const int width,
                                 const int height, const int pitch) {
    const size_t f = get_group_id(0);
    const int2 origin = origins[f];
    __global gray_vec_t *out = foveas + f * GRAY_VECS_PER_FOVEA;
    FCL_PIPELINE
    for (int y = 0; y < FOVEA_SIZE; ++y) {
        __global const uchar *row = frame + FCL_MIN(origin.y + y, height - 1) * pitch;
        FCL_UNROLL
        for (int j = 0; j < GRAY_VECS_PER_ROW; ++j) {
            const short16 pixels = strip_u8(row, origin.x + j * STRIP, width);
            out[y * GRAY_VECS_PER_ROW + j] = FCL_CONVERT(pixels, float16);
        }
    }
}
