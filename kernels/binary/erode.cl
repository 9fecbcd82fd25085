/*
 * Binary processor PE "erosion": a pixel stays white only if its whole structuring element is white.
 *   binary_erode        : 3x3 square (8-connected)   = cv2.erode(x, np.ones((3, 3)))
 *   binary_erode_cross  : 3x3 cross (4-connected)    = cv2.erode(x, cv2.getStructuringElement(
 *                                                         cv2.MORPH_CROSS, (3, 3)))
 * Border: outside pixels read as 1, i.e. they do not take part (cv2's default border value).
 * Work-group: (1, 1, 1), one fovea.
 * Built with -DFOVEACL_WORK_ITEMS=W: Work-group: (W, 1, 1), W lanes of one fovea (common/foveacl.h).
 */
#include "binary/window3x3.h"

#define ERODE_ROW_SQUARE(w, c, e) ((w) & (c) & (e))
#define ERODE_OUT_SQUARE(n, h, w, c, e, s) ((n) & (h) & (s))
#define ERODE_ROW_CROSS(w, c, e) (c)
#define ERODE_OUT_CROSS(n, h, w, c, e, s) ((n) & (w) & (c) & (e) & (s))

#define PE_binary_erode(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                                      \
    BIN_WINDOW_SWEEP(A, DST, ~0UL, ERODE_ROW_SQUARE, ERODE_OUT_SQUARE, WITH_STATUS, STATUS)
FCL_PE_KERNEL(binary_erode, B, B, B)
#define PE_binary_erode_cross(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS)                                      \
    BIN_WINDOW_SWEEP(A, DST, ~0UL, ERODE_ROW_CROSS, ERODE_OUT_CROSS, WITH_STATUS, STATUS)
FCL_PE_KERNEL(binary_erode_cross, B, B, B)
