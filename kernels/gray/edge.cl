/*
 * Grayscale processor PE "orientation-selective edge": a 3x3 Sobel compass mask, correlated with the
 * window (the same arithmetic as cv2.filter2D, which correlates).  The immediate selects the
 * orientation theta of the intensity gradient that gives a positive response, measured
 * counter-clockwise from the +x axis with y pointing up in the picture (row 0 is the top row):
 *
 *   imm 0:   0 deg   1:  45 deg         2:  90 deg         3: 135 deg
 *   -1  0  1         0  1  2            1  2  1            2  1  0
 *   -2  0  2        -1  0  1            0  0  0            1  0 -1
 *   -1  0  1        -2 -1  0           -1 -2 -1            0 -1 -2
 *
 * Reference: cv2.filter2D(x, -1, EDGE_KERNELS[theta], borderType=cv2.BORDER_REPLICATE).
 * Border: replicate.  Work-group: (1, 1, 1), one fovea.  Immediate: orientation index 0..3.
 */
#include "gray/window3x3.h"

__constant float EDGE_MASKS[4][9] = {
    {-1.0f, 0.0f, 1.0f, -2.0f, 0.0f, 2.0f, -1.0f, 0.0f, 1.0f},
    {0.0f, 1.0f, 2.0f, -1.0f, 0.0f, 1.0f, -2.0f, -1.0f, 0.0f},
    {1.0f, 2.0f, 1.0f, 0.0f, 0.0f, 0.0f, -1.0f, -2.0f, -1.0f},
    {2.0f, 1.0f, 0.0f, 1.0f, 0.0f, -1.0f, 0.0f, -1.0f, -2.0f},
};

inline gray_vec_t pe_edge(const gray_window_t w, const float orientation) {
    __constant const float *k = EDGE_MASKS[FCL_CLAMP((int)orientation, 0, 3)];
    return k[0] * w.nw + k[1] * w.n + k[2] * w.ne + k[3] * w.w + k[4] * w.c + k[5] * w.e +
           k[6] * w.sw + k[7] * w.s + k[8] * w.se;
}

GRAY_WINDOW_KERNEL(gray_edge, pe_edge)
