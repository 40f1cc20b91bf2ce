// Counts how many iterations of a loop of params.x iterations one invocation completes. A driver
// that ends loops after a shared budget (llvmpipe: 65 535 for all loops of an invocation
// together, gallivm's LP_MAX_TGSI_LOOP_ITERATIONS) completes fewer; the budget is silent.

@group(0) @binding(0) var<uniform> params: vec4<u32>; // x: iterations asked for
@group(0) @binding(1) var<storage, read_write> completed: array<real>;

@compute @workgroup_size(1)
fn loop_probe() {
    var count: real = 0.0;
    for (var i = 0u; i < params.x; i++) {
        count += 1.0;
    }
    completed[0] = count;
}
