// Where the lanes go (issue 26): a diagnostic build of the kernel that counts, per subgroup, the
// turns of each loop it runs and the lanes active in each turn. On lavapipe a subgroup is the
// eight lanes of one AVX2 register, and a loop turns until its last lane leaves, so
// active / (lanes x turns) is the share of the loop's lane-slots that did work.
// Host side: src/gpu/lanes.rs, which builds this kernel and reads the counts back.
//
// Not part of the kernel that renders: the hooks in the other files are comments,
// `// lanes: lanes_tick(LANES_...);`, which naga never sees, so every other kernel's module is the
// one it was without them. `lanes::instrument` uncomments them and appends this file. It uses
// subgroup operations, which validate only with naga's SUBGROUP capability and run only on a
// device opened with wgpu's `Features::SUBGROUP` (`GpuContext::with_subgroups`).
// Needs: nothing.

// The loops (and blocks) counted, by index into the counters: src/gpu/lanes.rs `Loop`, in the
// same order.
// `trace`'s bounce loop (shade.wgsl).
const LANES_BOUNCE: u32 = 0u;
// `trace_branching`'s loop (shade.wgsl), which transparent scenes run instead.
const LANES_BRANCHING: u32 = 1u;
// `bvh_closest` (bvh.wgsl) for closest hits: calls, the walk's loop, and its primitive loop.
const LANES_WALK_CALLS: u32 = 2u;
const LANES_WALK: u32 = 3u;
const LANES_LEAF: u32 = 4u;
// The same for shadow rays (its any-hit form).
const LANES_SHADOW_CALLS: u32 = 5u;
const LANES_SHADOW_WALK: u32 = 6u;
const LANES_SHADOW_LEAF: u32 = 7u;
// The loop over the lights (`direct` in shade.wgsl).
const LANES_LIGHTS: u32 = 8u;
// The shadow-ray block of a light's term (`light_term`): an `if`, which lavapipe runs in every
// turn of the light loop whatever its lanes, so its active lanes are set against that loop's.
const LANES_SHADOW_RAYS: u32 = 9u;
const LANES_LOOPS: u32 = 10u;

// Which of them count: bit k for loop k. The host writes the mask (`lanes::instrument`); a
// hook whose bit is off folds away, which is how the tests switch one off.
const LANES_ON: u32 = 0x3ffu;

// Per loop: turns (lo, hi), active lane-turns (lo, hi), lane-slots (lo, hi: turns times the
// lanes of the subgroup), two unused words; then the largest subgroup seen and the subgroups
// counted. Zeroed by wgpu at creation, summed over every dispatch of the frame.
@group(0) @binding(14) var<storage, read_write> lane_counts: array<atomic<u32>>;

// This invocation's counts: active turns of every loop, and the turns it was the subgroup's
// elected lane in (one lane per turn, so the subgroup's sum is its turns).
var<private> lanes_active: array<u32, LANES_LOOPS>;
var<private> lanes_turns: array<u32, LANES_LOOPS>;

// Whether this lane is the first active one of its subgroup: naga has no `subgroupElect`, and an
// exclusive prefix sum over the active lanes is 0 in exactly that one.
fn lanes_first() -> bool {
    return subgroupExclusiveAdd(1u) == 0u;
}

// At the top of each turn of loop `id` (or in its block): callers pass a constant, so the test
// of LANES_ON and the indices fold.
fn lanes_tick(id: u32) {
    if ((LANES_ON >> id) & 1u) == 0u {
        return;
    }
    lanes_active[id] += 1u;
    if lanes_first() {
        lanes_turns[id] += 1u;
    }
}

// Adds `v` to the 64-bit count whose low word is `lane_counts[word]`, the carry detected from
// the value the atomic returns (as `add_count` in render.wgsl).
fn lanes_add(word: u32, v: u32) {
    if v == 0u {
        return;
    }
    let old = atomicAdd(&lane_counts[word], v);
    if old + v < old {
        atomicAdd(&lane_counts[word + 1u], 1u);
    }
}

// At the end of `render`, at its top level, where every lane of the subgroup is active: the
// subgroup's sums, added by one lane. `present` is the subgroup's lanes, so a lane that had no
// pixel (at a tile's edge) counts as an idle one, as it is.
fn lanes_flush() {
    let present = subgroupAdd(1u);
    for (var k = 0u; k < LANES_LOOPS; k++) {
        let turns = subgroupAdd(lanes_turns[k]);
        let working = subgroupAdd(lanes_active[k]);
        if lanes_first() {
            lanes_add(8u * k, turns);
            lanes_add(8u * k + 2u, working);
            lanes_add(8u * k + 4u, turns * present);
        }
    }
    if lanes_first() {
        atomicMax(&lane_counts[8u * LANES_LOOPS], present);
        atomicAdd(&lane_counts[8u * LANES_LOOPS + 1u], 1u);
    }
}
