/*
 * Binary fovea memory port: pack.  One byte per pixel (0 = black, anything else = white) in, one bit
 * per pixel out, word k bit b of a row = column 32k+b (the 128-bit row of the binary BRAM).
 * Reference: np.packbits(x, axis=-1, bitorder="little") viewed as little-endian uint32.
 * Pointwise: no border.  Work-group: (1, 1, 1), one fovea.
 */
#include "common/foveacl.h"

/* 16 byte lanes to 16 bits, lane i -> bit i */
inline ulong bin_bytes_to_bits(const uchar16 v) {
    const short16 lanes = convert_short16(v != (uchar16)(0));
    const short16 weights = (short16)(1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096,
                                      8192, 16384, (short)0x8000);
    const short16 b = lanes & weights;
    const short8 b8 = b.lo | b.hi;
    const short4 b4 = b8.lo | b8.hi;
    const short2 b2 = b4.lo | b4.hi;
    return (ulong)(ushort)(b2.x | b2.y);
}

FCL_FOVEA_KERNEL void binary_pack(__global const uchar16 *src, __global bin_row_t *dst) {
    const size_t fovea = get_group_id(0);
    FCL_PIPELINE
    for (int y = 0; y < FOVEA_SIZE; ++y) {
        __global const uchar16 *row = src + (fovea * FOVEA_SIZE + y) * 8;
        ulong words[2] = {0UL, 0UL};
        FCL_UNROLL
        for (int j = 0; j < 8; ++j) words[j / 4] |= bin_bytes_to_bits(row[j]) << (16 * (j % 4));
        dst[fovea * FOVEA_SIZE + y] = (bin_row_t)(words[0], words[1]);
    }
}
