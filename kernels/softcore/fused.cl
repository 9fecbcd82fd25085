/*
 * The fused soft core: a whole fovea program in one launch, the way the FPGA's processor array
 * executes the MicroBlaze's instruction stream.
 *
 * Work-group: (1, 1, 1); work-group g is fovea g.  Its fovea context, its gray and binary
 * slots, lives in __local memory (the BRAM); the instruction words (foveacl/isa.py) are in __constant
 * memory.  The work-item decodes each word and runs the same PE sweeps as the standalone kernels,
 * local slot to local slot, with its own program counter: loops repeat while the fovea's own change
 * flag is set (at most max_iterations passes), control.skip_black ends the program for a black
 * fovea.  Slots the program reads before writing (live_in) are loaded first; slots it writes are
 * stored back at the end.
 *
 * The dispatch is generated from the op registry (foveacl/ops/registry.py) by
 * foveacl/softcore/fused.py, which puts it before this file: the #include of every PE file,
 * FUSED_SCRATCH (the __local memories their bodies use), FUSED_DISPATCH (one switch case per
 * opcode), and FUSED_SLOT_ARGS / FUSED_COPY_ALL for the slot counts it is built for.
 * A new PE needs no edit here.
 *
 * Outputs per fovea: every binary slot's status word (flags[slot * count + fovea], the last write's
 * white / black / change), how often each instruction ran (runs[fovea * length + pc]) and an
 * outcome (0 finished, 1 skipped, 2 a loop did not settle, 3 an opcode the build does not know).
 *
 * Border rules and arithmetic: those of each PE's own kernel file.  Local memory: FCL_GRAY_SLOTS x
 * 64 KiB + FCL_BINARY_SLOTS x 2 KiB + 4 KiB of reconstruction rows, 292 KiB for the paper's 4 + 16
 * slots, so a device with that much local memory per work-group (CPUs; not GPUs, whose limit is 48
 * to 228 KiB).
 */

#include "common/foveacl.h"

#if !defined(FUSED_DISPATCH) || !defined(FUSED_SCRATCH) || !defined(FUSED_SLOT_ARGS)
#error "softcore/fused.cl is built by foveacl.softcore.fused, which generates its dispatch"
#endif

#define FUSED_GRAY_SLOTS FCL_GRAY_SLOTS
#define FUSED_BINARY_SLOTS FCL_BINARY_SLOTS
#define FUSED_MAX_LOOP_DEPTH 8
#define FUSED_MAX_ISSUES (1UL << 40)

#define OUTCOME_FINISHED 0u
#define OUTCOME_SKIPPED 1u
#define OUTCOME_NOT_SETTLED 2u
#define OUTCOME_UNKNOWN_OPCODE 3u

/* unit << 6 | opcode, as the instruction word's fields (foveacl/isa.py) */
#define FCL_OP(unit, code) (((unit) << 6) | (code))

/* what the generated dispatch names: the slots and the gray row reader of the local memory */
#define FUSED_G(K) gray_slot[K]
#define FUSED_B(K) binary_slot[K]
#define FUSED_GRAY_TAPS gray_taps_local

/* the soft core's own instruction: drop the fovea when slot SLOT is all black */
#define PE_control_skip_black(SLOT)                                                                 \
    if (status_word[SLOT] & FCL_FLAG_BLACK) result = OUTCOME_SKIPPED;

/* move slot K between global and local memory when MASK has its bit (gray slots first, then binary);
 * the generated FUSED_COPY_ALL applies them to every slot, FUSED_SLOT_ARGS names the slots g0.. and
 * b0.. as kernel arguments */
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

FCL_FOVEA_KERNEL void softcore_fused(
    __constant const ulong *program, const uint length, const uint max_iterations,
    const uint live_in, const uint written, const uint count, FUSED_SLOT_ARGS,
    __global uint *restrict flags, __global uint *restrict runs, __global uint *restrict outcome) {
    __local gray_vec_t gray_slot[FUSED_GRAY_SLOTS][GRAY_VECS_PER_FOVEA];
    __local bin_beat_t binary_slot[FUSED_BINARY_SLOTS][BIN_BEATS_PER_FOVEA];
    FUSED_SCRATCH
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
        int writes_status = 0; /* the generated case sets it for a binary target */
        switch (FCL_OP(unit, code)) {
            FUSED_DISPATCH
            default:
                result = OUTCOME_UNKNOWN_OPCODE; /* the host checks programs: never reached */
                break;
        }
        if (result != OUTCOME_FINISHED) break;
        if (writes_status) status_word[t] = fcl_status_word(&status);
        if (closes) {
            if (writes_status && (status_word[t] & FCL_FLAG_CHANGE)) {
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
