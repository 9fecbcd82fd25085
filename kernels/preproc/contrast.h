/*
 * The contrast PE's window: a 7 x 7 zero-sum integer mask K over the uint8 frame (correlation, as
 * cv2.filter2D), computed strip by strip for a band and the rows around it (preproc/frame.h).
 *
 * K (row-major, 49 int16) comes from the host, compiled in (-DFCL_CONTRAST_K=k0,k1,...,k48), as an
 * FPGA bitstream has its mask in the logic: zero taps cost nothing and the multiplications fold
 * into shifts.  The host checks that K sums to zero and that its positive and its negative
 * coefficients each sum to at most 128, so every contrast value lies in [-32640, 32640] (int16).
 * The sums are formed in ushort lanes, modulo 2^16: exact, since the true result is in int16.
 *
 * Two ways to form the sums, picked by the host from the coefficients:
 *   general (FCL_CONTRAST_RINGS 0): the seven rows of K, 7 multiply-adds each, accumulated into
 *     the seven output rows that an input row reaches;
 *   rings (FCL_CONTRAST_RINGS 1): K is constant on each square ring around its centre (value c_e
 *     at Chebyshev distance e, as the default centre-surround mask), so
 *     K = sum_e (c_e - c_(e+1)) * box(2e + 1), c_4 = 0: a combination of the 1, 3, 5 and 7 box
 *     sums.  Per input row the box row sums h1, h3, h5, h7 nest (two adds each), and the row
 *     filter that an input row applies at vertical distance e is g_e = sum_(d >= e) w_d h_(2d+1):
 *     four row filters instead of 49 taps, whatever the coefficients.
 * Border: replicate (see preproc/frame.h).  Work-group: (1, 1, 1), one band of 32 rows.
 */
#ifndef FOVEACL_PREPROC_CONTRAST_H
#define FOVEACL_PREPROC_CONTRAST_H

#include "preproc/frame.h"

#ifndef FCL_CONTRAST_K
#error "FCL_CONTRAST_K is not defined: the host compiles the mask in (foveacl.machine.dimensions.contrast_define)"
#endif
__constant short k[49] = {FCL_CONTRAST_K};

#ifndef FCL_CONTRAST_RINGS
#define FCL_CONTRAST_RINGS 0
#endif

/* contrast rows a band's density needs: its 32 rows and the 7 x 7 window's 3 above and below */
#define CONTRAST_ROWS (BAND_ROWS + 2 * RADIUS)

/* 16 pixels of a uint8 row from column X0, as strip_u8 (preproc/frame.h) but kept as bytes */
inline uchar16 strip_bytes(__global const uchar *row, const int x0, const int width) {
    if (x0 < 0) return (uchar16)(row[0]);
    if (x0 >= width) return (uchar16)(row[width - 1]);
    const uchar16 v = *(__global const uchar16 *)(row + x0);
    if (x0 + STRIP <= width) return v;
    const uchar16 beyond = as_uchar16(FCL_CONVERT(STRIP_LANES >= (short16)(width - x0), char16));
    return (v & ~beyond) | ((uchar16)(row[width - 1]) & beyond);
}

/*
 * The seven taps (dx = -3 .. 3) of the strip at X0 of a uint8 row, widened to ushort16.  INTERIOR:
 * the columns X0 - 3 .. X0 + 18 lie inside the frame, so each tap is one unaligned load (and its
 * widening: one instruction on a SIMD CPU).  Otherwise the strips X0 - 16, X0 and X0 + 16 are read
 * with the replicate border, and the taps shuffled out of them (one byte-align each).
 */
#define UNALIGNED_TAP(ROW, X)                                                                       \
    FCL_CONVERT(*(__global const bytes16_unaligned_t *)((ROW) + (X)), ushort16)

/* always inlined: called once per input row, an out-of-line call would pass the taps in memory */
__attribute__((always_inline)) inline void byte_taps(__global const uchar *row, const int x0,
                                                     const int width, const bool interior,
                                                     ushort16 *d) {
    if (interior) {
        d[0] = UNALIGNED_TAP(row, x0 - 3);
        d[1] = UNALIGNED_TAP(row, x0 - 2);
        d[2] = UNALIGNED_TAP(row, x0 - 1);
        d[3] = UNALIGNED_TAP(row, x0);
        d[4] = UNALIGNED_TAP(row, x0 + 1);
        d[5] = UNALIGNED_TAP(row, x0 + 2);
        d[6] = UNALIGNED_TAP(row, x0 + 3);
        return;
    }
    const uchar16 left = strip_bytes(row, x0 - STRIP, width);
    const uchar16 centre = strip_bytes(row, x0, width);
    const uchar16 right = strip_bytes(row, x0 + STRIP, width);
    d[0] = FCL_CONVERT(FCL_SHUFFLE2(uchar16, left, centre, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22,
                                    23, 24, 25, 26, 27, 28),
                       ushort16);
    d[1] = FCL_CONVERT(FCL_SHUFFLE2(uchar16, left, centre, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23,
                                    24, 25, 26, 27, 28, 29),
                       ushort16);
    d[2] = FCL_CONVERT(FCL_SHUFFLE2(uchar16, left, centre, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24,
                                    25, 26, 27, 28, 29, 30),
                       ushort16);
    d[3] = FCL_CONVERT(centre, ushort16);
    d[4] = FCL_CONVERT(FCL_SHUFFLE2(uchar16, centre, right, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12,
                                    13, 14, 15, 16),
                       ushort16);
    d[5] = FCL_CONVERT(FCL_SHUFFLE2(uchar16, centre, right, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13,
                                    14, 15, 16, 17),
                       ushort16);
    d[6] = FCL_CONVERT(FCL_SHUFFLE2(uchar16, centre, right, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14,
                                    15, 16, 17, 18),
                       ushort16);
}

#if FCL_CONTRAST_RINGS
/* c_e, the mask on the square ring at distance e from its centre: K at (3 - e, 3 - e) */
#define RING(E) ((ushort)k[8 * (RADIUS - (E))])
/* the box weights w_e = c_e - c_(e+1) (c_4 = 0), as ushort16 (modulo 2^16) */
#define BOX_W3 ((ushort16)(RING(3)))
#define BOX_W2 ((ushort16)((ushort)(RING(2) - RING(3))))
#define BOX_W1 ((ushort16)((ushort)(RING(1) - RING(2))))
#define BOX_W0 ((ushort16)((ushort)(RING(0) - RING(1))))

/* one input row's share of the seven output rows it reaches (A0: 3 rows above it ... A6: below) */
#define CONTRAST_ROW(D, A0, A1, A2, A3, A4, A5, A6)                                                 \
    {                                                                                               \
        const ushort16 h1 = D[3], h3 = h1 + D[2] + D[4], h5 = h3 + D[1] + D[5];                     \
        const ushort16 h7 = h5 + D[0] + D[6];                                                       \
        const ushort16 g3 = BOX_W3 * h7, g2 = g3 + BOX_W2 * h5;                                     \
        const ushort16 g1 = g2 + BOX_W1 * h3, g0 = g1 + BOX_W0 * h1;                                \
        A0 += g3;                                                                                   \
        A1 += g2;                                                                                   \
        A2 += g1;                                                                                   \
        A3 += g0;                                                                                   \
        A4 += g1;                                                                                   \
        A5 += g2;                                                                                   \
        A6 += g3;                                                                                   \
    }
#else
/* ACC += row KROW of the mask applied to the seven taps (written out: the taps fold) */
#define KTAP(KROW, DX) ((ushort16)((ushort)k[(KROW) * 7 + (DX)]))
#define CONTRAST_ACCUMULATE(D, ACC, KROW)                                                           \
    ACC += KTAP(KROW, 0) * D[0] + KTAP(KROW, 1) * D[1] + KTAP(KROW, 2) * D[2] +                     \
           KTAP(KROW, 3) * D[3] + KTAP(KROW, 4) * D[4] + KTAP(KROW, 5) * D[5] + KTAP(KROW, 6) * D[6];

#define CONTRAST_ROW(D, A0, A1, A2, A3, A4, A5, A6)                                                 \
    {                                                                                               \
        CONTRAST_ACCUMULATE(D, A0, 6)                                                               \
        CONTRAST_ACCUMULATE(D, A1, 5)                                                               \
        CONTRAST_ACCUMULATE(D, A2, 4)                                                               \
        CONTRAST_ACCUMULATE(D, A3, 3)                                                               \
        CONTRAST_ACCUMULATE(D, A4, 2)                                                               \
        CONTRAST_ACCUMULATE(D, A5, 1)                                                               \
        CONTRAST_ACCUMULATE(D, A6, 0)                                                               \
    }
#endif

/* a strip whose taps lie inside the frame's columns: X0 - 3 .. X0 + 18 */
#define INTERIOR_STRIP(X0, WIDTH) ((X0) >= STRIP && (X0) + STRIP + RADIUS <= (WIDTH))

/* the taps of row R of the strip at X0, any strip and any row (clamped to the frame) */
__attribute__((always_inline)) inline void clamped_row_taps(__global const uchar *frame,
                                                            const int x0, const int width,
                                                            const int height, const int pitch,
                                                            const int r, ushort16 *d) {
    byte_taps(frame + FCL_CLAMP(r, 0, height - 1) * pitch, x0, width, INTERIOR_STRIP(x0, width), d);
}

/* the taps of row R of an interior strip (INTERIOR_STRIP), R inside the frame: seven loads */
__attribute__((always_inline)) inline void inner_row_taps(__global const uchar *frame,
                                                          const int x0, const int width,
                                                          const int height, const int pitch,
                                                          const int r, ushort16 *d) {
    byte_taps(frame + r * pitch, x0, width, true, d);
}

/*
 * The contrast rows FIRST .. FIRST + CONTRAST_ROWS - 1 of the strip at X0, from the input rows
 * FIRST - 3 .. FIRST + CONTRAST_ROWS + 2, whose taps ROW_TAPS (clamped_row_taps, or
 * inner_row_taps where they allow) reads; rows outside the frame are computed as if it went on.
 * A statement: as each row completes, ROW_DONE runs with j, the row's index from FIRST, and c, its
 * short16 contrast.  Two loops of fixed trip counts: the first 6 input rows fill the window.
 */
#define CONTRAST_SWEEP(ROW_TAPS, FRAME, X0, FIRST, WIDTH, HEIGHT, PITCH, ROW_DONE)                  \
    {                                                                                               \
        ushort16 a0 = 0, a1 = 0, a2 = 0, a3 = 0, a4 = 0, a5 = 0, a6 = 0; /* rows r-3 .. r+3 */      \
        FCL_PIPELINE                                                                                \
        for (int r = (FIRST)-RADIUS; r < (FIRST) + RADIUS; ++r) {                                   \
            ushort16 d[2 * RADIUS + 1];                                                             \
            ROW_TAPS((FRAME), (X0), (WIDTH), (HEIGHT), (PITCH), r, d);                              \
            CONTRAST_ROW(d, a0, a1, a2, a3, a4, a5, a6)                                             \
            WINDOW7_PUSH(a0, a1, a2, a3, a4, a5, a6, (ushort16)(0))                                 \
        }                                                                                           \
        FCL_PIPELINE                                                                                \
        for (int j = 0; j < CONTRAST_ROWS; ++j) {                                                   \
            ushort16 d[2 * RADIUS + 1];                                                             \
            ROW_TAPS((FRAME), (X0), (WIDTH), (HEIGHT), (PITCH), (FIRST) + RADIUS + j, d);           \
            CONTRAST_ROW(d, a0, a1, a2, a3, a4, a5, a6)                                             \
            const short16 c = as_short16(a0); /* a0 is complete: row FIRST + j */                   \
            ROW_DONE                                                                                \
            WINDOW7_PUSH(a0, a1, a2, a3, a4, a5, a6, (ushort16)(0))                                 \
        }                                                                                           \
    }

#endif /* FOVEACL_PREPROC_CONTRAST_H */
