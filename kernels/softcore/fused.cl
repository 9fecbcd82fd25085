/*
 * The fused soft core: a whole fovea program in one launch, the way the FPGA's processor array
 * executes the MicroBlaze's instruction stream.
 *
 * Work-group: (1, 1, 1); work-group g is fovea g.  Its fovea context, 4 gray and 16 binary
 * slots, lives in __local memory (the BRAM); the instruction words (host/isa.py) are in __constant
 * memory.  The work-item decodes each word and runs the same PE sweeps as the standalone kernels,
 * local slot to local slot, with its own program counter: loops repeat while the fovea's own change
 * flag is set (at most max_iterations passes), control.skip_black ends the program for a black
 * fovea.  Slots the program reads before writing (live_in) are loaded first; slots it writes are
 * stored back at the end.
 *
 * Outputs per fovea: every binary slot's status word (flags[slot * count + fovea], the last write's
 * white / black / change), how often each instruction ran (runs[fovea * length + pc]) and an
 * outcome (0 finished, 1 skipped, 2 a loop did not settle).
 *
 * Border rules and arithmetic: those of each PE's own kernel file.  Local memory: 4 x 64 KiB + 16 x
 * 2 KiB + 4 KiB of reconstruction rows, so this kernel needs a device with 292 KiB of local memory
 * per work-group (CPUs; not GPUs, whose limit is 48 to 228 KiB).
 */
#include "binary/dilate.cl"
#include "binary/erode.cl"
#include "binary/logic.cl"
#include "binary/reconstruct.cl"
#include "binary/remove_single_pixels.cl"
#include "gray/arithmetic.cl"
#include "gray/diffusion.cl"
#include "gray/edge.cl"
#include "gray/local_average.cl"
#include "gray/threshold.cl"

#define FUSED_GRAY_SLOTS FCL_GRAY_SLOTS
#define FUSED_BINARY_SLOTS FCL_BINARY_SLOTS
#define FUSED_MAX_LOOP_DEPTH 8
#define FUSED_MAX_ISSUES (1UL << 40)

#define OUTCOME_FINISHED 0u
#define OUTCOME_SKIPPED 1u
#define OUTCOME_NOT_SETTLED 2u

/* unit << 6 | opcode, as in host/isa.py */
#define OP(unit, code) (((unit) << 6) | (code))
#define GRAY 0
#define BINARY 1
#define CONTROL 2

/* copy a 128-row local array to beats (reconstruction results) */
inline void fused_rows_to_beats(__local const bin_row_t *rows, __local bin_beat_t *beats,
                                fcl_status_t *status) {
    FCL_PIPELINE
    for (int i = 0; i < BIN_BEATS_PER_FOVEA; ++i) {
        const bin_beat_t beat = bin_rows_beat(rows, i);
        fcl_status_beat(status, beat, beats[i]);
        beats[i] = beat;
    }
}

/* beats of MARKER & MASK into the reconstruction's row arrays */
inline void fused_load_rows(__local const bin_beat_t *marker, __local const bin_beat_t *mask,
                            __local bin_row_t *grown, __local bin_row_t *limit) {
    FCL_PIPELINE
    for (int i = 0; i < BIN_BEATS_PER_FOVEA; ++i) {
        const bin_beat_t m = mask[i], g = marker[i] & m;
        const int y = i * BIN_ROWS_PER_BEAT;
        limit[y] = m.s01;
        limit[y + 1] = m.s23;
        limit[y + 2] = m.s45;
        limit[y + 3] = m.s67;
        grown[y] = g.s01;
        grown[y + 1] = g.s23;
        grown[y + 2] = g.s45;
        grown[y + 3] = g.s67;
    }
}

#define FUSED_GRAY_ARGS(k) __global gray_vec_t *restrict g##k
#define FUSED_BINARY_ARGS(k) __global bin_beat_t *restrict b##k

/* move slot K between global and local memory when MASK has its bit (gray bits 0..3, binary 4..19) */
#define FUSED_GRAY_COPY(K, MASK, TO_LOCAL)                                                          \
    if ((MASK) >> (K) & 1u) {                                                                       \
        FCL_PIPELINE                                                                                \
        for (int i = 0; i < GRAY_VECS_PER_FOVEA; ++i) {                                             \
            if (TO_LOCAL)                                                                           \
                gray_slot[K][i] = g##K[gray_base + i];                                              \
            else                                                                                    \
                g##K[gray_base + i] = gray_slot[K][i];                                              \
        }                                                                                           \
    }
#define FUSED_BINARY_COPY(K, MASK, TO_LOCAL)                                                        \
    if ((MASK) >> (FUSED_GRAY_SLOTS + (K)) & 1u) {                                                  \
        FCL_PIPELINE                                                                                \
        for (int i = 0; i < BIN_BEATS_PER_FOVEA; ++i) {                                             \
            if (TO_LOCAL)                                                                           \
                binary_slot[K][i] = b##K[binary_base + i];                                          \
            else                                                                                    \
                b##K[binary_base + i] = binary_slot[K][i];                                          \
        }                                                                                           \
    }
#define FUSED_COPY_ALL(MASK, TO_LOCAL)                                                              \
    FUSED_GRAY_COPY(0, MASK, TO_LOCAL)                                                              \
    FUSED_GRAY_COPY(1, MASK, TO_LOCAL)                                                              \
    FUSED_GRAY_COPY(2, MASK, TO_LOCAL)                                                              \
    FUSED_GRAY_COPY(3, MASK, TO_LOCAL)                                                              \
    FUSED_BINARY_COPY(0, MASK, TO_LOCAL)                                                            \
    FUSED_BINARY_COPY(1, MASK, TO_LOCAL)                                                            \
    FUSED_BINARY_COPY(2, MASK, TO_LOCAL)                                                            \
    FUSED_BINARY_COPY(3, MASK, TO_LOCAL)                                                            \
    FUSED_BINARY_COPY(4, MASK, TO_LOCAL)                                                            \
    FUSED_BINARY_COPY(5, MASK, TO_LOCAL)                                                            \
    FUSED_BINARY_COPY(6, MASK, TO_LOCAL)                                                            \
    FUSED_BINARY_COPY(7, MASK, TO_LOCAL)                                                            \
    FUSED_BINARY_COPY(8, MASK, TO_LOCAL)                                                            \
    FUSED_BINARY_COPY(9, MASK, TO_LOCAL)                                                            \
    FUSED_BINARY_COPY(10, MASK, TO_LOCAL)                                                           \
    FUSED_BINARY_COPY(11, MASK, TO_LOCAL)                                                           \
    FUSED_BINARY_COPY(12, MASK, TO_LOCAL)                                                           \
    FUSED_BINARY_COPY(13, MASK, TO_LOCAL)                                                           \
    FUSED_BINARY_COPY(14, MASK, TO_LOCAL)                                                           \
    FUSED_BINARY_COPY(15, MASK, TO_LOCAL)

FCL_FOVEA_KERNEL void softcore_fused(
    __constant const ulong *program, const uint length, const uint max_iterations,
    const uint live_in, const uint written, const uint count, FUSED_GRAY_ARGS(0),
    FUSED_GRAY_ARGS(1), FUSED_GRAY_ARGS(2), FUSED_GRAY_ARGS(3), FUSED_BINARY_ARGS(0),
    FUSED_BINARY_ARGS(1), FUSED_BINARY_ARGS(2), FUSED_BINARY_ARGS(3), FUSED_BINARY_ARGS(4),
    FUSED_BINARY_ARGS(5), FUSED_BINARY_ARGS(6), FUSED_BINARY_ARGS(7), FUSED_BINARY_ARGS(8),
    FUSED_BINARY_ARGS(9), FUSED_BINARY_ARGS(10), FUSED_BINARY_ARGS(11), FUSED_BINARY_ARGS(12),
    FUSED_BINARY_ARGS(13), FUSED_BINARY_ARGS(14), FUSED_BINARY_ARGS(15),
    __global uint *restrict flags, __global uint *restrict runs, __global uint *restrict outcome) {
    __local gray_vec_t gray_slot[FUSED_GRAY_SLOTS][GRAY_VECS_PER_FOVEA];
    __local bin_beat_t binary_slot[FUSED_BINARY_SLOTS][BIN_BEATS_PER_FOVEA];
    __local bin_row_t grown[FOVEA_SIZE];
    __local bin_row_t limit[FOVEA_SIZE];
    __local uint status_word[FUSED_BINARY_SLOTS];
    __local uint loop_start[FUSED_MAX_LOOP_DEPTH], loop_passes[FUSED_MAX_LOOP_DEPTH];

    const size_t fovea = get_group_id(0);
    const size_t gray_base = fovea * GRAY_VECS_PER_FOVEA;
    const size_t binary_base = fovea * BIN_BEATS_PER_FOVEA;
    FUSED_COPY_ALL(live_in, 1)

    /* per-slot status and the loop stack are indexed by instruction fields: local, not private,
     * arrays (Oclgrind's checker mishandles dynamically indexed private arrays) */
    FCL_UNROLL
    for (int k = 0; k < FUSED_BINARY_SLOTS; ++k) status_word[k] = FCL_FLAG_BLACK;
    int depth = 0;
    uint result = OUTCOME_FINISHED;
    for (uint pc = 0; pc < length; ++pc) runs[fovea * length + pc] = 0u;

    /* every loop makes at most max_iterations passes per entry, so programs end long before this */
    uint pc = 0;
    for (ulong issued = 0; issued < FUSED_MAX_ISSUES && pc < length; ++issued) {
        const ulong word = program[pc];
        const uint unit = (uint)(word >> 60) & 0xFu, code = (uint)(word >> 54) & 0x3Fu;
        const uint a = (uint)(word >> 49) & 0x1Fu, b = (uint)(word >> 44) & 0x1Fu;
        const uint t = (uint)(word >> 39) & 0x1Fu;
        const int opens = (int)(word >> 38) & 1, closes = (int)(word >> 37) & 1;
        const float imm = as_float((uint)word);
        if (opens && (depth == 0 || loop_start[depth - 1] != pc)) {
            loop_start[depth] = pc;
            loop_passes[depth] = 0u;
            ++depth;
        }
        runs[fovea * length + pc] += 1u;
        fcl_status_t status;
        fcl_status_init(&status);
        switch (OP(unit, code)) {
            case OP(GRAY, 0):
                GRAY_WINDOW_SWEEP(gray_taps_local, gray_slot[a], gray_slot[t], pe_local_average,
                                  imm);
                break;
            case OP(GRAY, 1):
                GRAY_WINDOW_SWEEP(gray_taps_local, gray_slot[a], gray_slot[t], pe_diffusion, imm);
                break;
            case OP(GRAY, 2):
                GRAY_WINDOW_SWEEP(gray_taps_local, gray_slot[a], gray_slot[t], pe_edge, imm);
                break;
            case OP(GRAY, 3):
                GRAY_THRESHOLD_SWEEP(gray_slot[a], (gray_vec_t)(imm), binary_slot[t], 1, &status);
                break;
            case OP(GRAY, 4):
                GRAY_THRESHOLD_SWEEP(gray_slot[a], gray_slot[b][fcl_j], binary_slot[t], 1,
                                     &status);
                break;
            case OP(GRAY, 5):
                GRAY_POINTWISE_SWEEP(gray_slot[a], gray_slot[b], 0.0f, gray_slot[t], x + y);
                break;
            case OP(GRAY, 6):
                GRAY_POINTWISE_SWEEP(gray_slot[a], gray_slot[b], 0.0f, gray_slot[t], x - y);
                break;
            case OP(GRAY, 7):
                GRAY_POINTWISE_SWEEP(gray_slot[a], gray_slot[b], 0.0f, gray_slot[t], x * y);
                break;
            case OP(GRAY, 8):
                GRAY_POINTWISE_SWEEP(gray_slot[a], gray_slot[a], 0.0f, gray_slot[t], GRAY_ABS(x));
                break;
            case OP(GRAY, 9):
                GRAY_POINTWISE_SWEEP(gray_slot[a], gray_slot[a], imm, gray_slot[t], x + s);
                break;
            case OP(GRAY, 10):
                GRAY_POINTWISE_SWEEP(gray_slot[a], gray_slot[a], imm, gray_slot[t], x * s);
                break;
            case OP(BINARY, 0):
                BIN_WINDOW_SWEEP(binary_slot[a], binary_slot[t], ~0UL, ERODE_ROW_SQUARE,
                                 ERODE_OUT_SQUARE, 1, &status);
                break;
            case OP(BINARY, 1):
                BIN_WINDOW_SWEEP(binary_slot[a], binary_slot[t], ~0UL, ERODE_ROW_CROSS,
                                 ERODE_OUT_CROSS, 1, &status);
                break;
            case OP(BINARY, 2):
                BIN_WINDOW_SWEEP(binary_slot[a], binary_slot[t], 0UL, DILATE_ROW_SQUARE,
                                 DILATE_OUT_SQUARE, 1, &status);
                break;
            case OP(BINARY, 3):
                BIN_WINDOW_SWEEP(binary_slot[a], binary_slot[t], 0UL, DILATE_ROW_CROSS,
                                 DILATE_OUT_CROSS, 1, &status);
                break;
            case OP(BINARY, 4):
                BIN_WINDOW_SWEEP(binary_slot[a], binary_slot[t], 0UL, SINGLE_ROW_ANY,
                                 SINGLE_OUT_HAS_NEIGHBOUR, 1, &status);
                break;
            case OP(BINARY, 5):
                fused_load_rows(binary_slot[a], binary_slot[b], grown, limit);
                bin_reconstruct_rows(grown, limit);
                fused_rows_to_beats(grown, binary_slot[t], &status);
                break;
            case OP(BINARY, 6):
                BIN_POINTWISE_SWEEP(binary_slot[a], binary_slot[b], binary_slot[t], x & y, 1,
                                    &status);
                break;
            case OP(BINARY, 7):
                BIN_POINTWISE_SWEEP(binary_slot[a], binary_slot[b], binary_slot[t], x | y, 1,
                                    &status);
                break;
            case OP(BINARY, 8):
                BIN_POINTWISE_SWEEP(binary_slot[a], binary_slot[b], binary_slot[t], x ^ y, 1,
                                    &status);
                break;
            case OP(BINARY, 9):
                BIN_POINTWISE_SWEEP(binary_slot[a], binary_slot[a], binary_slot[t], ~x, 1,
                                    &status);
                break;
            case OP(CONTROL, 0):
                if (status_word[a] & FCL_FLAG_BLACK) result = OUTCOME_SKIPPED;
                break;
            default:
                result = OUTCOME_NOT_SETTLED; /* the host checks programs: never reached */
                break;
        }
        if (result != OUTCOME_FINISHED) break;
        const int binary_target = unit == BINARY || (unit == GRAY && (code == 3 || code == 4));
        if (binary_target) status_word[t] = fcl_status_word(&status);
        if (closes) {
            if (binary_target && (status_word[t] & FCL_FLAG_CHANGE)) {
                if (++loop_passes[depth - 1] >= max_iterations) {
                    result = OUTCOME_NOT_SETTLED;
                    break;
                }
                pc = loop_start[depth - 1];
                continue;
            }
            --depth;
        }
        ++pc;
    }
    if (result == OUTCOME_FINISHED && pc < length) result = OUTCOME_NOT_SETTLED;
    FUSED_COPY_ALL(written, 0)
    FCL_UNROLL
    for (int k = 0; k < FUSED_BINARY_SLOTS; ++k) flags[k * count + fovea] = status_word[k];
    outcome[fovea] = result;
}
