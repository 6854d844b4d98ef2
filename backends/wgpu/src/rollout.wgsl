// The rollout kernel's fixed part: one invocation per rollout, the twin of RolloutJob::evaluate
// in mppi's rollout.rs. The assembler defines NX, NU, PAIRS, HORIZON, State, Control and
// `data` before this, and appends the parts' functions and `main` after it.

struct Job {
    samples: u32,
    key0: u32,
    key1: u32,
    // Bit 0: sample noise (else evaluate the nominal); bit 1: white diagonal noise;
    // bit 2: cost the state after each control; bit 3: add the control-cost term.
    flags: u32,
    rho: f32,
    innovation: f32,
    dt: f32,
    unused: u32,
}

const SAMPLED: u32 = 1u;
const WHITE: u32 = 2u;
const AFTER_EACH_CONTROL: u32 = 4u;
const CONTROL_COST: u32 = 8u;

@group(0) @binding(0) var<uniform> job: Job;
// state, nominal (time-major), control min, control max, Cholesky factor (row-major),
// control-cost gradient (time-major).
@group(0) @binding(1) var<storage, read> solve: array<f32>;
@group(0) @binding(3) var<storage, read_write> costs: array<f32>;

const STATE_AT: u32 = 0u;
const NOMINAL_AT: u32 = NX;
const MIN_AT: u32 = NOMINAL_AT + HORIZON * NU;
const MAX_AT: u32 = MIN_AT + NU;
const FACTOR_AT: u32 = MAX_AT + NU;
const GRADIENT_AT: u32 = FACTOR_AT + NU * NU;

// The clipped controls of step t of rollout k; `previous` is the AR(1) state of the noise.
fn rollout_control(k: u32, t: u32, previous: ptr<function, Control>) -> Control {
    var u: Control;
    let mean = NOMINAL_AT + t * NU;
    if (job.flags & SAMPLED) == 0u {
        for (var ch = 0u; ch < NU; ch++) {
            u[ch] = mppi_clip(solve[mean + ch], solve[MIN_AT + ch], solve[MAX_AT + ch]);
        }
        return u;
    }
    var z: Control;
    let key = vec2<u32>(job.key0, job.key1);
    for (var p = 0u; p < PAIRS; p++) {
        let n = mppi_normal_pair(key, (k * HORIZON + t) * PAIRS + p);
        z[2u * p] = n.x;
        if 2u * p + 1u < NU {
            z[2u * p + 1u] = n.y;
        }
    }
    if (job.flags & WHITE) != 0u {
        for (var ch = 0u; ch < NU; ch++) {
            let sigma = solve[FACTOR_AT + ch * NU + ch];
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
        u[ch] = mppi_clip(solve[mean + ch] + z[ch], solve[MIN_AT + ch], solve[MAX_AT + ch]);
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
