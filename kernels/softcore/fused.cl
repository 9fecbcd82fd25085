/*
 * The fused soft core: a whole fovea program in one launch, the way the FPGA's processor array
 * executes the MicroBlaze's instruction stream.
 *
 * Work-group: (1, 1, 1); work-group g is fovea g.  The instruction words (foveacl/isa.py) are in
 * __constant memory.  The work-item decodes each word and runs the same PE sweeps as the
 * standalone kernels, with its own program counter: loops repeat while the fovea's own change
 * flag is set (at most max_iterations passes), control.skip_black ends the program for a black
 * fovea.
 *
 * Built per program.  foveacl/softcore/fused_plan.py generates what comes before this file from the
 * program and the op registry: the #include of the PE files it uses, FUSED_SCRATCH (the __local
 * memories their bodies use), FUSED_SLOT_ARGS (one kernel argument per slot the program names),
 * FUSED_LOCAL_SLOTS (the slots kept in __local memory, the BRAM, where the device has room; the
 * others stay in global memory), FUSED_LOAD / FUSED_STORE (the local slots' copies in and out)
 * and FUSED_DISPATCH: one switch case per distinct instruction, keyed by its word's bits 63..39
 * (unit, opcode, sources, target), expanding the PE's body macro on its operands.  A new PE needs
 * no edit here.  Slots read before written (and binary targets, for their change flags) are loaded
 * first; local slots an instruction wrote are stored back at the end.
 *
 * Outputs per fovea: every binary slot's status word (flags[slot * count + fovea], the last write's
 * white / black / change), how often each instruction ran (runs[fovea * length + pc]) and an
 * outcome (0 finished, 1 skipped, 2 a loop did not settle, 3 an instruction the build does not
 * dispatch).
 *
 * Border rules and arithmetic: those of each PE's own kernel file.  Local memory: the local slots
 * (64 KiB gray, 2 KiB binary), the scratch memories, and 128 bytes of status words and loop stacks;
 * the plan keeps it within the device's (the OpenCL 1.2 minimum of 32 KiB holds the detector's
 * binary slots).
 */

#include "common/foveacl.h"

#if !defined(FUSED_DISPATCH) || !defined(FUSED_SCRATCH) || !defined(FUSED_SLOT_ARGS)
#error "softcore/fused.cl is built by foveacl.softcore.fused_plan, which generates its dispatch"
#endif

#define FUSED_BINARY_SLOTS FCL_BINARY_SLOTS
#define FUSED_MAX_LOOP_DEPTH 8
#define FUSED_MAX_ISSUES (1UL << 40)

#define OUTCOME_FINISHED 0u
#define OUTCOME_SKIPPED 1u
#define OUTCOME_NOT_SETTLED 2u
#define OUTCOME_UNKNOWN_OPCODE 3u

/* the soft core's own instruction: drop the fovea when slot SLOT is all black */
#define PE_control_skip_black(SLOT)                                                                 \
    if (status_word[SLOT] & FCL_FLAG_BLACK) result = OUTCOME_SKIPPED;

/* N slot elements from FROM to TO (a local slot and its fovea in global memory).  A statement. */
#define FUSED_COPY(TO, FROM, N)                                                                     \
    {                                                                                               \
        FCL_PIPELINE                                                                                \
        for (int fcl_i = 0; fcl_i < (N); ++fcl_i) (TO)[fcl_i] = (FROM)[fcl_i];                      \
    }

FCL_FOVEA_KERNEL void softcore_fused(
    __constant const ulong *program, const uint length, const uint max_iterations,
    const uint count, FUSED_SLOT_ARGS, __global uint *restrict flags, __global uint *restrict runs,
    __global uint *restrict outcome) {
    FUSED_LOCAL_SLOTS
    FUSED_SCRATCH
    __local uint status_word[FUSED_BINARY_SLOTS];
    __local uint loop_start[FUSED_MAX_LOOP_DEPTH], loop_passes[FUSED_MAX_LOOP_DEPTH];

    const size_t fovea = get_group_id(0);
    const size_t gray_base = fovea * GRAY_VECS_PER_FOVEA;
    const size_t binary_base = fovea * BIN_BEATS_PER_FOVEA;
    (void)gray_base;
    (void)binary_base;
    FUSED_LOAD

    /* per-slot status and the loop stack are indexed by instruction fields: local, not private,
     * arrays (Oclgrind's checker mishandles dynamically indexed private arrays) */
    FCL_UNROLL
    for (int k = 0; k < FUSED_BINARY_SLOTS; ++k) status_word[k] = FCL_FLAG_BLACK;
    int depth = 0;
    uint result = OUTCOME_FINISHED;
    uint dirty = 0u; /* the local slots written, bit k for the k-th (the generated cases set it) */
    for (uint pc = 0; pc < length; ++pc) runs[fovea * length + pc] = 0u;

    /* every loop makes at most max_iterations passes per entry, so programs end long before this */
    uint pc = 0;
    for (ulong issued = 0; issued < FUSED_MAX_ISSUES && pc < length; ++issued) {
        const ulong word = program[pc];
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
        switch ((uint)(word >> 39)) {
            FUSED_DISPATCH
            default:
                result = OUTCOME_UNKNOWN_OPCODE; /* built for this program: never reached */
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
    FUSED_STORE
    (void)dirty;
    FCL_UNROLL
    for (int k = 0; k < FUSED_BINARY_SLOTS; ++k) flags[k * count + fovea] = status_word[k];
    outcome[fovea] = result;
}
