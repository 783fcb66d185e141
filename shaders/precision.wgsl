// The precision of the kernel's geometry. Ray origins and directions, every intersection test
// (spheres, planes, triangles, BVH boxes), hit points, normals, error bounds, ray offsets,
// reflected directions and light directions are `real`; the scene's buffers, the camera's
// settings, the sample positions, shading (the BRDF, lights' radiance, throughput, the bail-out
// table) and the film stay f32 in every build. The f64 kernel is this same source with the two
// declarations below replaced (src/gpu/shader.rs `precision_source`), built only on adapters
// with SHADER_F64. No CPU twin, as the CPU reference is f64 throughout.
// Needs: nothing.

alias real = f32;
// Unit roundoff of `real` (2^-24; 2^-53 in the f64 kernel), for the error bounds in intersect.wgsl.
const UNIT_ROUNDOFF: real = 5.9604645e-8;
