/*
 * Binary processor PE "dilation": a pixel becomes white if any pixel of its structuring element is.
 *   binary_dilate        : 3x3 square (8-connected)  = cv2.dilate(x, np.ones((3, 3)))
 *   binary_dilate_cross  : 3x3 cross (4-connected)   = cv2.dilate(x, cv2.getStructuringElement(
 *                                                         cv2.MORPH_CROSS, (3, 3)))
 * Border: outside pixels read as 0, i.e. they do not take part (cv2's default border value).
 * Work-group: (1, 1, 1), one fovea.
 * Built with -DFOVEACL_WORK_ITEMS=W: Work-group: (W, 1, 1), W lanes of one fovea (common/foveacl.h).
 */
#include "binary/window3x3.h"

#define DILATE_ROW_SQUARE(w, c, e) ((w) | (c) | (e))
#define DILATE_OUT_SQUARE(n, h, w, c, e, s) ((n) | (h) | (s))
#define DILATE_ROW_CROSS(w, c, e) (c)
#define DILATE_OUT_CROSS(n, h, w, c, e, s) ((n) | (w) | (c) | (e) | (s))

#define PE_binary_dilate(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                                      \
    BIN_WINDOW_SWEEP(A, DST, 0UL, DILATE_ROW_SQUARE, DILATE_OUT_SQUARE, WITH_STATUS, STATUS)
FCL_PE_KERNEL(binary_dilate, B, B, B)
#define PE_binary_dilate_cross(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                                      \
    BIN_WINDOW_SWEEP(A, DST, 0UL, DILATE_ROW_CROSS, DILATE_OUT_CROSS, WITH_STATUS, STATUS)
FCL_PE_KERNEL(binary_dilate_cross, B, B, B)
