// The rollout kernel's fixed part: one invocation per rollout, the twin of RolloutJob::evaluate
// in mppi's rollout.rs. The assembler defines before this NX, NU, PAIRS, HORIZON, WORKGROUP,
// State, Control, `data`, the Job struct and its flag bits and the solve buffer's offsets
// (*_AT), all generated from the Rust side; it appends the parts' records and functions and
// the glue `main` calls (mppi_costs_*, mppi_model_step).

@group(0) @binding(0) var<uniform> job: Job;
// Sections at the *_AT offsets: state, nominal, control bounds, noise factor, control-cost
// gradient, noise spread, log-normal factor, FIR taps and their scales, knot terms.
@group(0) @binding(1) var<storage, read> solve: array<f32>;
@group(0) @binding(3) var<storage, read_write> costs: array<f32>;
// The clipped controls of the step before the one being costed (at the first step, the command
// applied last): the parts' functions may read it, as Batch::previous on the CPU.
var<private> mppi_previous_control: Control;

// The (normal-log-normal) pair at one counter with the solve's generator (chosen when the
// kernel is assembled): Draws::at in mppi's draws.rs.
fn draw_at(key: vec2<u32>, counter: u32) -> vec2<f32> {
    let n = mppi_generator_pair(key, counter);
    if (job.flags & LOG_NORMAL) == 0u {
        return n;
    }
    let m = mppi_generator_pair(mppi_log_normal_key(key), counter);
    let s = solve[LOG_NORMAL_AT];
    let mu = solve[LOG_NORMAL_AT + 1u];
    return vec2<f32>(n.x * mppi_exp(mu + s * m.x), n.y * mppi_exp(mu + s * m.y));
}

// The raw draws of pair p of step t of rollout k, interpolated from knots or through the FIR
// over earlier steps when coloured: Draws::pair.
fn draw_pair(key: vec2<u32>, k: u32, t: u32, p: u32) -> vec2<f32> {
    if (job.flags & KNOTS) != 0u {
        let at = KNOTS_AT + t * 8u;
        var a = 0.0f;
        var b = 0.0f;
        for (var m = 0u; m < 4u; m++) {
            let d = draw_at(key, (k * HORIZON + u32(solve[at + m])) * PAIRS + p);
            let w = solve[at + 4u + m];
            a += w * d.x;
            b += w * d.y;
        }
        return vec2<f32>(a, b);
    }
    if (job.flags & COLOURED) == 0u {
        return draw_at(key, (k * HORIZON + t) * PAIRS + p);
    }
    var a = 0.0f;
    var b = 0.0f;
    for (var i = 0u; i <= t; i++) {
        let d = draw_at(key, (k * HORIZON + t - i) * PAIRS + p);
        let h = solve[TAPS_AT + i];
        a += h * d.x;
        b += h * d.y;
    }
    let scale = solve[TAP_SCALE_AT + t];
    return vec2<f32>(a * scale, b * scale);
}

// The clipped controls of step t of rollout k; `previous` is the AR(1) state of the noise. The
// shaped noise is scaled per channel by the spread; rollout 0 is the nominal with NOMINAL_FIRST.
fn rollout_control(k: u32, t: u32, previous: ptr<function, Control>) -> Control {
    var u: Control;
    let mean = NOMINAL_AT + t * NU;
    if (job.flags & SAMPLED) == 0u || (k == 0u && (job.flags & NOMINAL_FIRST) != 0u) {
        for (var ch = 0u; ch < NU; ch++) {
            u[ch] = mppi_clip(solve[mean + ch], solve[MIN_AT + ch], solve[MAX_AT + ch]);
        }
        return u;
    }
    var z: Control;
    let key = vec2<u32>(job.key0, job.key1);
    for (var p = 0u; p < PAIRS; p++) {
        let n = draw_pair(key, k, t, p);
        z[2u * p] = n.x;
        if 2u * p + 1u < NU {
            z[2u * p + 1u] = n.y;
        }
    }
    if (job.flags & WHITE) != 0u {
        for (var ch = 0u; ch < NU; ch++) {
            let sigma = solve[FACTOR_AT + ch * NU + ch] * solve[SPREAD_AT + ch];
            u[ch] = mppi_clip(solve[mean + ch] + sigma * z[ch], solve[MIN_AT + ch], solve[MAX_AT + ch]);
        }
        return u;
    }
    // e = L z, rows from the last so that row i still reads the raw z_j, j < i.
    for (var r = 0u; r < NU; r++) {
        let i = NU - 1u - r;
        var e = solve[FACTOR_AT + i * NU + i] * z[i];
        for (var j = 0u; j < i; j++) {
            e += solve[FACTOR_AT + i * NU + j] * z[j];
        }
        z[i] = e;
    }
    if job.rho > 0.0f {
        for (var ch = 0u; ch < NU; ch++) {
            if t > 0u {
                z[ch] = job.rho * (*previous)[ch] + job.innovation * z[ch];
            }
            (*previous)[ch] = z[ch];
        }
    }
    for (var ch = 0u; ch < NU; ch++) {
        u[ch] = mppi_clip(solve[mean + ch] + solve[SPREAD_AT + ch] * z[ch], solve[MIN_AT + ch], solve[MAX_AT + ch]);
    }
    return u;
}

// The control-cost term of step t: sum over channels of g (u - mean).
fn control_cost_step(t: u32, control: Control, acc: f32) -> f32 {
    var u = control;
    var a = acc;
    for (var ch = 0u; ch < NU; ch++) {
        a += solve[GRADIENT_AT + t * NU + ch] * (u[ch] - solve[NOMINAL_AT + t * NU + ch]);
    }
    return a;
}

// False for inf and NaN (exponent bits all ones): WGSL has no isNan, and a compiler may fold
// comparisons with NaN, so the test is on the bits.
fn finite_value(v: f32) -> bool {
    return (bitcast<u32>(v) & 0x7f800000u) != 0x7f800000u;
}

fn finite_state(state: State) -> bool {
    var x = state;
    var ok = true;
    for (var i = 0u; i < NX; i++) {
        ok = ok && finite_value(x[i]);
    }
    return ok;
}

fn finite_control(control: Control) -> bool {
    var u = control;
    var ok = true;
    for (var ch = 0u; ch < NU; ch++) {
        ok = ok && finite_value(u[ch]);
    }
    return ok;
}

// The cost of a rollout: NaN (as the CPU kernel writes it) unless its states, controls and
// total are all finite, whatever the cost terms made of a non-finite state.
fn checked_cost(finite: bool, total: f32) -> f32 {
    if finite && finite_value(total) {
        return total;
    }
    return bitcast<f32>(0x7fc00000u);
}

// Integrates, costs and sums rollout k, in the CPU kernel's order of operations.
@compute @workgroup_size(WORKGROUP)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let k = id.x;
    if k >= job.samples {
        return;
    }
    var x: State;
    for (var i = 0u; i < NX; i++) {
        x[i] = solve[STATE_AT + i];
    }
    var finite = finite_state(x);
    for (var ch = 0u; ch < NU; ch++) {
        mppi_previous_control[ch] = mppi_clip(solve[PREVIOUS_AT + ch], solve[MIN_AT + ch], solve[MAX_AT + ch]);
    }
    var previous: Control;
    var control_cost = 0.0f;
    let after = (job.flags & AFTER_EACH_CONTROL) != 0u;
    mppi_costs_initial();
    for (var t = 0u; t < HORIZON; t++) {
        let u = rollout_control(k, t, &previous);
        finite = finite && finite_control(u);
        if (job.flags & CONTROL_COST) != 0u {
            control_cost = control_cost_step(t, u, control_cost);
        }
        if after {
            x = mppi_model_step(x, u);
            finite = finite && finite_state(x);
        }
        mppi_costs_running(t, x, u);
        if !after && t + 1u < HORIZON {
            x = mppi_model_step(x, u);
            finite = finite && finite_state(x);
        }
        mppi_previous_control = u;
    }
    var total = mppi_costs_total(x);
    if (job.flags & CONTROL_COST) != 0u {
        total += control_cost;
    }
    costs[k] = checked_cost(finite, total);
}
