/*
 * Binary fovea memory port: unpack.  One bit per pixel in, one byte per pixel out (0 or 1).
 * Reference: np.unpackbits(words.view(np.uint8), axis=-1, bitorder="little").
 * Pointwise: no border.  Work-group: (1, 1, 1), one fovea.
 */
#include "common/foveacl.h"

FCL_FOVEA_KERNEL void binary_unpack(__global const bin_row_t *src, __global uchar16 *dst) {
    const size_t fovea = get_group_id(0);
    const ushort16 weights = (ushort16)(1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096,
                                        8192, 16384, 32768);
    FCL_PIPELINE
    for (int y = 0; y < FOVEA_SIZE; ++y) {
        const bin_row_t row = src[fovea * FOVEA_SIZE + y];
        __global uchar16 *out = dst + (fovea * FOVEA_SIZE + y) * 8;
        FCL_UNROLL
        for (int j = 0; j < 8; ++j) {
            const ushort bits = (ushort)((j < 4 ? row.x : row.y) >> (16 * (j % 4)));
            out[j] = convert_uchar16(((ushort16)(bits) & weights) != (ushort16)(0)) & (uchar16)(1);
        }
    }
}
