//! Where the lanes go (issue 26): a diagnostic build of the kernel that counts, for each of its
//! loops, the turns every subgroup takes and the lanes active in each (shaders/lanes.wgsl).
//!
//! On lavapipe a subgroup is the eight lanes of one AVX2 register and a loop turns until its last
//! lane has left, so `active / slots` is the share of a loop's lane-slots that did work; the rest
//! were lanes whose path, walk or light had already ended, idling while the others went on.
//!
//! The hooks in the kernel's files are comments (`// lanes: lanes_tick(LANES_...);`), so the
//! kernel that renders is the module it was without them: naga never sees a comment. `instrument`
//! uncomments them and appends shaders/lanes.wgsl, whose subgroup operations need a device
//! opened with `Features::SUBGROUP` (`GpuContext::with_subgroups`). `whitted bench --lanes`
//! prints the counts per scene (src/bench/lanes.rs).

use super::shader::ShaderFile;

/// shaders/lanes.wgsl: the counters and the hooks' bodies. Not in `shader::SOURCES`: it validates
/// only with naga's SUBGROUP capability (`validate_with_subgroups`).
pub const LANE_STATS: ShaderFile =
    ShaderFile { name: "lanes.wgsl", text: include_str!("../../shaders/lanes.wgsl"), twin: Some("src/gpu/lanes.rs") };

/// The prefix that makes a line of the kernel a hook.
pub const HOOK: &str = "// lanes: ";

/// The binding of the counters (shaders/lanes.wgsl `lane_counts`), in the instrumented kernel only.
pub const BINDING: u32 = 14;

/// What the kernel counts, in the order of the `LANES_*` indices of shaders/lanes.wgsl.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Loop {
    /// `trace`'s bounce loop (shaders/shade.wgsl).
    Bounce,
    /// `trace_branching`'s loop, which scenes with transmission run instead.
    Branching,
    /// Calls of `bvh_closest` for a closest hit (shaders/bvh.wgsl): its lanes are those that
    /// need the walk.
    WalkCalls,
    /// The walk's loop over nodes, closest hits.
    Walk,
    /// Its loop over a node's primitives.
    Leaf,
    /// Calls of `bvh_closest` for a shadow ray (its any-hit form).
    ShadowCalls,
    /// The any-hit walk's loop.
    ShadowWalk,
    /// Its loop over primitives.
    ShadowLeaf,
    /// The loop over the lights (`direct` in shaders/shade.wgsl, on both paths).
    Lights,
    /// The shadow-ray block of a light's term: an `if`, which lavapipe runs in every turn of
    /// the light loop whatever its lanes (docs/lavapipe.md, item 3).
    ShadowRays,
}

impl Loop {
    /// Every loop, in index order.
    pub const ALL: [Loop; 10] = [
        Loop::Bounce,
        Loop::Branching,
        Loop::WalkCalls,
        Loop::Walk,
        Loop::Leaf,
        Loop::ShadowCalls,
        Loop::ShadowWalk,
        Loop::ShadowLeaf,
        Loop::Lights,
        Loop::ShadowRays,
    ];

    /// Its index in the counters, `LANES_*` in shaders/lanes.wgsl.
    pub fn index(self) -> usize {
        Loop::ALL.iter().position(|l| *l == self).expect("in ALL")
    }

    /// The name of its index constant in shaders/lanes.wgsl.
    pub fn constant(self) -> &'static str {
        match self {
            Loop::Bounce => "LANES_BOUNCE",
            Loop::Branching => "LANES_BRANCHING",
            Loop::WalkCalls => "LANES_WALK_CALLS",
            Loop::Walk => "LANES_WALK",
            Loop::Leaf => "LANES_LEAF",
            Loop::ShadowCalls => "LANES_SHADOW_CALLS",
            Loop::ShadowWalk => "LANES_SHADOW_WALK",
            Loop::ShadowLeaf => "LANES_SHADOW_LEAF",
            Loop::Lights => "LANES_LIGHTS",
            Loop::ShadowRays => "LANES_SHADOW_RAYS",
        }
    }
}

/// A set of `Loop`s, bit k for the loop of index k: which hooks an instrumented kernel counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Loops(pub u32);

impl Loops {
    /// Every loop.
    pub const ALL: Loops = Loops((1 << Loop::ALL.len()) - 1);

    /// This set without `l`.
    pub fn without(self, l: Loop) -> Loops {
        Loops(self.0 & !(1 << l.index()))
    }

    /// Whether `l` is in the set.
    pub fn contains(self, l: Loop) -> bool {
        self.0 & (1 << l.index()) != 0
    }
}

/// 32-bit words of the counters: eight per loop, then the largest subgroup and the subgroups.
pub const WORDS: usize = 8 * Loop::ALL.len() + 2;

/// `source` (a kernel as `shader::kernel_source_with` gives it) instrumented: its hooks
/// uncommented, counting `loops`, with shaders/lanes.wgsl appended.
pub fn instrument(source: &str, loops: Loops) -> String {
    let mut out = String::with_capacity(source.len() + LANE_STATS.text.len());
    for line in source.lines() {
        let body = line.trim_start();
        match body.strip_prefix(HOOK) {
            Some(call) => {
                out.push_str(&line[..line.len() - body.len()]);
                out.push_str(call);
            }
            None => out.push_str(line),
        }
        out.push('\n');
    }
    let mask = "const LANES_ON: u32 = 0x3ffu;";
    assert_eq!(LANE_STATS.text.matches(mask).count(), 1, "lanes.wgsl declares LANES_ON once");
    out.push_str("// ---- lanes.wgsl ----\n");
    out.push_str(&LANE_STATS.text.replacen(mask, &format!("const LANES_ON: u32 = {:#x}u;", loops.0), 1));
    out
}

/// One loop's counts over a frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct LoopCounts {
    /// Turns, summed over subgroups: one per turn of the loop in which some lane was active.
    pub turns: u64,
    /// Active lanes summed over those turns.
    pub active: u64,
    /// Lanes of the subgroup summed over those turns: the lane-slots the turns took.
    pub slots: u64,
}

impl LoopCounts {
    /// `active / slots`; `None` where the loop never turned.
    pub fn activity(&self) -> Option<f64> {
        (self.slots > 0).then(|| self.active as f64 / self.slots as f64)
    }
}

/// What an instrumented render counted.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct LaneCounts {
    /// The largest subgroup a flush saw (8 on lavapipe with AVX2).
    pub subgroup: u32,
    /// The subgroups that ran the kernel, summed over dispatches.
    pub subgroups: u64,
    /// Per loop, in `Loop::ALL` order.
    pub loops: Vec<(Loop, LoopCounts)>,
}

impl LaneCounts {
    /// The counters' words as read back.
    pub fn from_words(w: &[u32]) -> LaneCounts {
        assert_eq!(w.len(), WORDS, "the lane counters");
        let word64 = |i: usize| w[i] as u64 | (w[i + 1] as u64) << 32;
        let loops = Loop::ALL
            .iter()
            .map(|&l| {
                let b = 8 * l.index();
                (l, LoopCounts { turns: word64(b), active: word64(b + 2), slots: word64(b + 4) })
            })
            .collect();
        let n = 8 * Loop::ALL.len();
        LaneCounts { subgroup: w[n], subgroups: w[n + 1] as u64, loops }
    }

    /// The counts of `l`.
    pub fn get(&self, l: Loop) -> LoopCounts {
        self.loops.iter().find(|(k, _)| *k == l).map(|(_, c)| *c).unwrap_or_default()
    }
}
