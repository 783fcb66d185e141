// Whitted shading, iterative. CPU twin: `Tracer::trace` in src/cpu/shade.rs (recursive, as the book writes it).
// The loop carries the throughput T (the product of kr * cr so far) and adds T * direct(hit) per
// bounce: the same sum as the book's recursion L = direct + kr cr trace(depth + 1), term for term.
// Shading is f32 in every kernel; the geometry it starts from (the hit, the directions toward the
// eye and the lights, the reflected ray) is `real` (precision.wgsl).
// Needs: scene.wgsl.

// The shading effects a specialised kernel may leave out (see scene.wgsl).
override HAS_SHADOWS: bool = true;
override HAS_SPECULAR: bool = true;
override HAS_REFLECTION: bool = true;
// Some material reflects, whatever max_depth: the kernel counts the paths the limit cuts at a
// mirror (`cut`) even where, at depth 0, it traces no reflection.
override HAS_MIRRORS: bool = true;
override HAS_EMISSION: bool = true;
// The certified bail-out (src/bailout.rs): off in a kernel specialised to a scene without one,
// and in the general kernel a threshold of 0 never stops a path.
override HAS_BAILOUT: bool = true;
// Some material transmits (Transparent): paths split, and `trace` hands them to
// `trace_branching` and its stack of pending rays (the general kernel where `settings.transmits`
// says so). Off, that code and its stack compile away, and `trace` is the throughput loop it
// was before transmission existed.
override HAS_TRANSMISSION: bool = true;
// Some Dielectric filters by distance (`absorbed`): off, a glass scene spends nothing on it.
override HAS_FILTERS: bool = true;

@group(0) @binding(11) var<uniform> bailout_table: BailoutTable;

// One sample's ray counts (crate::stats). A path has at most 1001 hits (MAX_DEPTH + 1), each
// with at most one shadow ray per light, so u32 holds them for up to 4 million lights, more than
// a light buffer of one storage binding holds; render.wgsl adds each sample's counts into the
// invocation's 64-bit totals. `reflected` is also the path's depth, the deepest bounce it took.
struct Counts {
    eye_hits: u32,
    reflected: u32,
    shadow: u32,
    bailouts: u32,     // 0 or 1: whether the bail-out stopped the path (per branch with transmission)
    saved: u32,        // the reflections the depth limit still allowed where it stopped (summed per branch)
    cut: u32,          // 0 or 1 (per branch with transmission): cut by max_depth while it could still add light
    refracted: u32,    // transmitted rays spawned (trace_branching only)
    dropped: u32,      // branches the stack had no room for (trace_branching only)
    deepest: u32,      // the deepest ray's depth (trace_branching only; else `reflected` is it)
}

// Whether a path stops instead of spawning a reflected ray with throughput `t` that could still
// reflect `k` more times: the most that ray could add is below the threshold in every channel.
// Twin: `Bailout::stops` in src/bailout.rs.
fn bails_out(t: vec3<f32>, k: u32) -> bool {
    let most = t * bailout_table.remaining[k].xyz;
    return max(most.x, max(most.y, most.z)) < settings.bailout;
}

// The least light a path cut by max_depth must still be able to add to count as cut, 2^-100.
// Twin: `MIN_LIGHT` in src/bailout.rs, which says why it is not 0.
const MIN_LIGHT: f32 = 7.888609052210118e-31;

// Whether a path that max_depth cuts at a mirror, whose reflection would carry throughput `t`,
// could still add light: `t` times the most one more hit returns (the table's R(0)).
// Twin: `cut_could_add_light` in src/bailout.rs.
fn cut_could_add_light(t: vec3<f32>) -> bool {
    let most = t * bailout_table.remaining[0].xyz;
    return max(most.x, max(most.y, most.z)) >= MIN_LIGHT;
}

// The book's perfect transmitter (Suffern ch. 27): which way a ray refracts at a transparent
// surface, and when it cannot (total internal reflection). src/cpu/transmit.rs gives the rule
// for inside and outside and the floating-point reasoning. In `real`, as the directions are.
// Twin: `Refraction` in src/cpu/transmit.rs.
struct Refraction {
    wt: vec3<real>,   // the transmitted direction (unit), zero at total internal reflection
    eta: real,        // ior entering, 1 / ior leaving
    tir: bool,
}

// The refraction of the ray arriving along -wo at a surface of index `ior` whose outward
// shading normal is `ns`. Twin: `refraction` in src/cpu/transmit.rs.
fn refraction(wo: vec3<real>, ns: vec3<real>, ior: real) -> Refraction {
    var cos_i = dot(ns, wo);
    var n = ns;
    var eta = ior;
    if cos_i < 0.0 {
        cos_i = -cos_i;
        n = -n;
        eta = 1.0 / eta;
    }
    let cos_t2 = 1.0 - (1.0 - cos_i * cos_i) / (eta * eta);
    if cos_t2 < 0.0 {
        return Refraction(vec3<real>(0.0), eta, true);
    }
    let wt = -wo / eta - (sqrt(cos_t2) - cos_i / eta) * n;
    return Refraction(wt, eta, false);
}

// How a material transmits (`Material::transmits`, pack.wgsl).
const TRANSPARENT: u32 = 1u;
const DIELECTRIC: u32 = 2u;

// The Fresnel reflectance of a dielectric interface (the book's `FresnelReflector::fresnel`).
// Twin: `fresnel` in src/cpu/transmit.rs, which gives the floating-point reasoning.
fn fresnel(wo: vec3<real>, ns: vec3<real>, ior: real) -> real {
    var cos_i = dot(ns, wo);
    var eta = ior;
    if cos_i < 0.0 {
        cos_i = -cos_i;
        eta = 1.0 / eta;
    }
    let cos_t = sqrt(max(1.0 - (1.0 - cos_i * cos_i) / (eta * eta), 0.0));
    let r_parallel = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_perpendicular = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    return 0.5 * (r_parallel * r_parallel + r_perpendicular * r_perpendicular);
}

// What a transmitting hit spawns: the refraction, each child's weight and the filter of the
// side each child travels on. Twin: `Split` in src/cpu/transmit.rs.
struct Split {
    r: Refraction,
    kr: vec3<f32>,               // reflected: 1 at total internal reflection, else kr cr or F
    kt: vec3<f32>,               // transmitted: kt / eta^2 or (1 - F) / eta^2; 0 at TIR
    cf_reflected: vec3<f32>,     // white but for a Dielectric: cf_out entering, cf_in leaving
    cf_transmitted: vec3<f32>,
}

// The book's `Transparent::shade` and `Dielectric::shade` up to their two `trace_ray` calls.
// pack.wgsl: a Transparent's `emission` slot holds (kt, ior, 0); a Dielectric's `reflect` holds
// cf_in, `reflects` the bits of its ior and `emission` cf_out. Twin: `split` in
// src/cpu/transmit.rs.
fn split(m: Material, wo: vec3<real>, ns: vec3<real>) -> Split {
    let dielectric = m.transmits == DIELECTRIC;
    let ior = real(select(m.emission.y, bitcast<f32>(m.reflects), dielectric));
    let r = refraction(wo, ns, ior);
    let entering = dot(ns, wo) >= 0.0;
    var cf_r = vec3<f32>(1.0);
    var cf_t = vec3<f32>(1.0);
    if dielectric {
        cf_r = select(m.reflect, m.emission, entering);
        cf_t = select(m.emission, m.reflect, entering);
    }
    if r.tir {
        return Split(r, vec3<f32>(1.0), vec3<f32>(0.0), cf_r, cf_t);
    }
    let eta = f32(r.eta);
    if dielectric {
        let f = f32(fresnel(wo, ns, ior));
        return Split(r, vec3<f32>(f), vec3<f32>((1.0 - f) / (eta * eta)), cf_r, cf_t);
    }
    return Split(r, m.reflect, vec3<f32>(m.emission.x / (eta * eta)), cf_r, cf_t);
}

// What a filter `cf` leaves of the light that travels `t` through it, cf^t per channel; a
// channel at 1 stays exactly 1, and where `hit` is false (the ray met nothing, t infinite) every
// filtered channel is 0. Twin: `absorbed` in src/cpu/transmit.rs.
fn absorbed(cf: vec3<f32>, t: f32, hit: bool) -> vec3<f32> {
    let through = exp2(t * log2(cf));
    let far = select(vec3<f32>(0.0), through, vec3<bool>(hit) & (cf > vec3<f32>(0.0)));
    return select(far, vec3<f32>(1.0), cf >= vec3<f32>(1.0));
}

// What a light's contribution at a hit depends on: the hit, the direction back along the ray,
// the shading normal turned toward it, and the material.
struct Surface {
    h: Hit,
    wo: vec3<real>,
    n: vec3<real>,
    m: Material,
}

// The scene's light i: from registers where the scene is there, else from the
// scene's buffers.
fn scene_light(i: u32) -> Light {
    if IN_REGISTERS {
        return reg_light(i);
    }
    return get_light(i);
}

// The unit direction from `p` toward the light.
fn toward_light(light: Light, p: vec3<real>) -> vec3<real> {
    let position = vec3<real>(light.position);
    var wi = position;
    if light.kind == 0u {
        wi = normalize(position - p);
    }
    return wi;
}

// Whether the shadow ray from the hit toward `light` (direction `wi`) is blocked.
fn blocked(light: Light, s: Surface, wi: vec3<real>, counts: ptr<function, Counts>) -> bool {
    // lanes: lanes_tick(LANES_SHADOW_RAYS);
    (*counts).shadow += 1u;
    let o = offset_origin(s.h, wi);
    var t_max = T_MAX;
    if light.kind == 0u {
        t_max = length(vec3<real>(light.position) - o);
    }
    return occluded(Ray(o, wi), t_max);
}

// The diffuse and glossy specular term of a light toward `wi`, where `ndotwi` is n . wi in f32,
// zero unless `lit`.
fn lit_term(light: Light, s: Surface, wi: vec3<real>, ndotwi: f32, lit: bool) -> vec3<f32> {
    var l = vec3<f32>(0.0);
    if lit {
        var f = s.m.diffuse;
        if HAS_SPECULAR && s.m.has_specular != 0u {
            // The BRDF's vectors, in f32.
            let wi_f = vec3<f32>(wi);
            let n_f = vec3<f32>(s.n);
            let r = -wi_f + 2.0 * ndotwi * n_f;
            let rdotwo = dot(r, vec3<f32>(s.wo));
            if rdotwo > 0.0 {
                f += s.m.specular * pow(rdotwo, s.m.exp);
            }
        }
        l = f * light.radiance * ndotwi;
    }
    return l;
}

// One light's term, zero when it faces away or is in shadow: the shadow ray cast here.
fn light_term(light: Light, s: Surface, counts: ptr<function, Counts>) -> vec3<f32> {
    let wi = toward_light(light, s.h.p);
    let ndotwi = dot(vec3<f32>(s.n), vec3<f32>(wi));
    var lit = ndotwi > 0.0;
    if lit && HAS_SHADOWS && light.shadows != 0u {
        lit = !blocked(light, s, wi, counts);
    }
    return lit_term(light, s, wi, ndotwi, lit);
}

// With lights that cast shadows beside lights that cast none (the host's
// `Features::shadowless_lights`, src/scene/features.rs), `direct` casts the shadow rays in a loop
// over the casting lights alone, before the loop over every light adds the terms; otherwise each
// light's term casts its own (`light_term`). Lavapipe runs an `if` whose lanes are all off
// (docs/lavapipe.md, item 3), so a shadow ray in the term of a light that casts none was a whole
// masked walk per hit: 18% of Sierpinski's kernel instructions on Mesa 22.3.6, for its
// shadowless fill light. Where every light casts, the second loop only costs (hence the two
// forms; docs/lavapipe.md, "Keeping the lanes busy"). The general kernel takes the loop form, so
// tests/suite/parity.rs `specialised_kernels_match_the_general_kernel_bit_for_bit` holds the two
// to each other on every scene whose lights all cast.
override SHADOW_LOOP: bool = true;

// Which of the `count` (at most 32) lights from `first` on reach the hit unshadowed, for
// SHADOW_LOOP: bit k for light first + k, set unless that light casts shadows, faces the hit and
// its shadow ray is blocked.
fn unshadowed(s: Surface, first: u32, count: u32, counts: ptr<function, Counts>) -> u32 {
    var open = 0xffffffffu;
    // The casting lights' bits (a light's flag is the same in every lane). Tested at the end of
    // the body (docs/lavapipe.md, item 3), as every loop here: count is at least 1.
    var casters = 0u;
    var k = 0u;
    loop {
        casters |= select(0u, 1u << k, scene_light(first + k).shadows != 0u);
        k++;
        if k >= count {
            break;
        }
    }
    if casters != 0u {
        loop {
            let j = firstTrailingBit(casters);
            casters &= casters - 1u;
            let light = scene_light(first + j);
            let wi = toward_light(light, s.h.p);
            if dot(vec3<f32>(s.n), vec3<f32>(wi)) > 0.0 && blocked(light, s, wi, counts) {
                open &= ~(1u << j);
            }
            if casters == 0u {
                break;
            }
        }
    }
    return open;
}

// Ambient plus every light's term, in index order.
fn direct(s: Surface, counts: ptr<function, Counts>) -> vec3<f32> {
    var l = s.m.ambient;
    let n = light_count();
    if n == 0u {
        return l;
    }
    if HAS_SHADOWS && SHADOW_LOOP {
        // 32 lights at a time (one turn for every shipped scene).
        var first = 0u;
        loop {
            let count = min(n - first, 32u);
            let open = unshadowed(s, first, count, counts);
            var k = 0u;
            loop {
                // lanes: lanes_tick(LANES_LIGHTS);
                let light = scene_light(first + k);
                let wi = toward_light(light, s.h.p);
                let ndotwi = dot(vec3<f32>(s.n), vec3<f32>(wi));
                l += lit_term(light, s, wi, ndotwi, ndotwi > 0.0 && ((open >> k) & 1u) != 0u);
                k++;
                if k >= count {
                    break;
                }
            }
            first += 32u;
            if first >= n {
                break;
            }
        }
    } else {
        var i = 0u;
        loop {
            // lanes: lanes_tick(LANES_LIGHTS);
            l += light_term(scene_light(i), s, counts);
            i++;
            if i >= n {
                break;
            }
        }
    }
    return l;
}

fn trace(primary: Ray, counts: ptr<function, Counts>) -> vec3<f32> {
    // The general kernel (HAS_TRANSMISSION left on) asks the scene.
    if HAS_TRANSMISSION && settings.transmits != 0u {
        return trace_branching(primary, counts);
    }
    var ray = primary;
    var l = vec3<f32>(0.0);
    var throughput = vec3<f32>(1.0);
    for (var depth = 0u; ; depth++) {
        // lanes: lanes_tick(LANES_BOUNCE);
        let c = closest_hit(ray);
        if c.kind == KIND_MISS {
            l += throughput * settings.background;
            break;
        }
        if depth == 0u {
            (*counts).eye_hits += 1u;
        }
        let h = hit_record(c, ray);
        let m = get_material(h.material);
        if HAS_EMISSION && m.emissive != 0u {
            l += throughput * m.emission;
            break;
        }
        let wo = -ray.d;
        let n = select(h.ns, -h.ns, dot(h.ns, wo) < 0.0);
        l += throughput * direct(Surface(h, wo, n, m), counts);
        // One exit for every path the loop ends here, as before the cut counter: on Mesa
        // 22.3.6 a second break in this loop cost the sphere scenes 40-50% (docs/lavapipe.md).
        // The cut test is arithmetic on the lanes that leave, with no branch of its own.
        if !HAS_REFLECTION || m.reflects == 0u || depth >= settings.max_depth {
            if HAS_MIRRORS {
                (*counts).cut = select(0u, 1u, (m.reflects != 0u) & cut_could_add_light(throughput * m.reflect));
            }
            break;
        }
        let next = throughput * m.reflect;
        if HAS_BAILOUT && bails_out(next, settings.max_depth - depth - 1u) {
            (*counts).bailouts = 1u;
            (*counts).saved = settings.max_depth - depth;
            break;
        }
        (*counts).reflected += 1u;
        throughput = next;
        let wr = -wo + 2.0 * dot(n, wo) * n;
        ray = Ray(offset_origin(h, wr), wr);
    }
    return l;
}


// ---- shade.wgsl: branching ----
// (A section of its own: a kernel built with HAS_TRANSMISSION off gets a stub in its place,
// src/gpu/shader.rs `NO_BRANCHING`, since Mesa inlines it before the constant removes it.)
// The pending rays of a path that split: a transparent hit follows the brighter of its two
// children and pushes the other. Following one branch to its end before taking the next is the
// recursion's depth-first order, and each transparent hit on the followed path pushes at most
// one entry, so a path of depth D needs at most D entries. Overflow rule: a branch that finds
// the stack full is not traced, and is counted (`rays.dropped`). The general kernel's size;
// a kernel specialised to a scene has `STACK_DEPTH` entries (src/gpu/shader.rs writes it in).
// Twin: `STACK_SIZE` in src/scene/features.rs.
const STACK_SIZE: u32 = 32u;
// The entries in use: the scene's `max_depth` up to STACK_SIZE (`Features::stack_depth`).
override STACK_DEPTH: u32 = STACK_SIZE;

struct Pending {
    ray: Ray,
    throughput: vec3<f32>,
    depth: u32,
    cf: vec3<f32>,     // the filter of the medium it travels through (white: none)
}

// The bail-out where paths split: a branch of throughput `t` that could still reflect `k`
// times is not traced when the most it could add fits in what is left of the threshold after
// the branches this sample has already skipped (`spent`), and then takes that much. So the
// light a sample's whole tree skips stays below `settings.bailout`, as one stop does on a path
// that never splits (where `spent` is still 0 and this is `bails_out`). A threshold of 0 never
// skips. Twin: `Bailout::skips` in src/bailout.rs.
fn skips_branch(t: vec3<f32>, k: u32, spent: ptr<function, f32>, counts: ptr<function, Counts>) -> bool {
    let most = t * bailout_table.remaining[k].xyz;
    let m = max(most.x, max(most.y, most.z));
    if m < settings.bailout - *spent {
        *spent += m;
        (*counts).bailouts += 1u;
        (*counts).saved += k + 1u;
        return true;
    }
    return false;
}

// `trace` for scenes where some material transmits: the same throughput loop, with the book's
// Transparent and Dielectric (ch. 27-28, `split`) at transmitting hits and a stack in place of
// the recursion's second call. A ray a Dielectric spawns carries its side's filter, applied to
// the throughput once its hit distance is known, as the book's `cf.powc(t)` after `trace_ray`.
// At a split the bail-out (`skips_branch`) is asked of the followed branch, then of the other.
// CPU twin: `Tracer::transmit` in src/cpu/shade.rs, which asks in the same order.
fn trace_branching(primary: Ray, counts: ptr<function, Counts>) -> vec3<f32> {
    var stack: array<Pending, STACK_SIZE>;
    var pending = 0u;
    var ray = primary;
    var l = vec3<f32>(0.0);
    var throughput = vec3<f32>(1.0);
    var depth = 0u;
    var cf = vec3<f32>(1.0);
    var spent = 0.0;
    loop {
        // lanes: lanes_tick(LANES_BRANCHING);
        (*counts).deepest = max((*counts).deepest, depth);
        // Whether this ray's path ends here; then the next pending one, if any, is taken.
        var ends = true;
        let c = closest_hit(ray);
        if HAS_FILTERS {
            throughput *= absorbed(cf, f32(c.t), c.kind != KIND_MISS);
        }
        if c.kind == KIND_MISS {
            l += throughput * settings.background;
        } else {
            if depth == 0u {
                (*counts).eye_hits += 1u;
            }
            let h = hit_record(c, ray);
            let m = get_material(h.material);
            if HAS_EMISSION && m.emissive != 0u {
                l += throughput * m.emission;
            } else {
                let wo = -ray.d;
                let n = select(h.ns, -h.ns, dot(h.ns, wo) < 0.0);
                l += throughput * direct(Surface(h, wo, n, m), counts);
                let wr = -wo + 2.0 * dot(n, wo) * n;
                if m.transmits != 0u {
                    let s = split(m, wo, h.ns);
                    let kr = s.kr;
                    let kt = s.kt;
                    if depth >= settings.max_depth {
                        (*counts).cut += select(0u, 1u, cut_could_add_light(throughput * max(kr, kt)));
                    } else {
                        let k = settings.max_depth - depth - 1u;
                        // At total internal reflection the one child is the whole reflected ray
                        // (kr = 1); otherwise the transmitted ray and, where the mirror part is
                        // not zero, the reflected one, the brighter followed.
                        var follow = Pending(Ray(offset_origin(h, wr), wr), throughput * kr, depth + 1u, s.cf_reflected);
                        var follow_reflects = true;
                        var other = follow;
                        var has_other = false;
                        if !s.r.tir {
                            let wt = s.r.wt;
                            let transmitted = Pending(Ray(offset_origin(h, wt), wt), throughput * kt, depth + 1u, s.cf_transmitted);
                            has_other = max(kr.x, max(kr.y, kr.z)) > 0.0;
                            if has_other && max(kr.x, max(kr.y, kr.z)) > max(kt.x, max(kt.y, kt.z)) {
                                other = transmitted;
                            } else {
                                follow = transmitted;
                                follow_reflects = false;
                            }
                        }
                        var follows = true;
                        if HAS_BAILOUT {
                            follows = !skips_branch(follow.throughput, k, &spent, counts);
                            has_other = has_other && !skips_branch(other.throughput, k, &spent, counts);
                        }
                        let traced_reflection = (follows && follow_reflects) || (has_other && !follow_reflects);
                        let traced_transmission = (follows && !follow_reflects) || (has_other && follow_reflects);
                        (*counts).reflected += select(0u, 1u, traced_reflection);
                        (*counts).refracted += select(0u, 1u, traced_transmission);
                        if has_other && !follows {
                            follow = other;
                            follows = true;
                            has_other = false;
                        }
                        if has_other {
                            if pending < STACK_DEPTH {
                                stack[pending] = other;
                                pending += 1u;
                            } else {
                                (*counts).dropped += 1u;
                            }
                        }
                        if follows {
                            ray = follow.ray;
                            throughput = follow.throughput;
                            depth = follow.depth;
                            cf = follow.cf;
                            ends = false;
                        }
                    }
                } else if HAS_REFLECTION && m.reflects != 0u {
                    if depth >= settings.max_depth {
                        (*counts).cut += select(0u, 1u, cut_could_add_light(throughput * m.reflect));
                    } else {
                        let next = throughput * m.reflect;
                        if !(HAS_BAILOUT && skips_branch(next, settings.max_depth - depth - 1u, &spent, counts)) {
                            (*counts).reflected += 1u;
                            throughput = next;
                            ray = Ray(offset_origin(h, wr), wr);
                            depth += 1u;
                            cf = vec3<f32>(1.0);
                            ends = false;
                        }
                    }
                }
            }
        }
        if ends {
            if pending == 0u {
                break;
            }
            pending -= 1u;
            let p = stack[pending];
            ray = p.ray;
            throughput = p.throughput;
            depth = p.depth;
            cf = p.cf;
        }
    }
    return l;
}
