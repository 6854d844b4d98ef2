// WGSL twin of Costmap: data = a CostmapData; the costed cells (row-major, row 0 at the bottom)
// are device_data[mppi_device_base + row * width + column]. Same operations in the same
// order as GridFrame::lookup.
fn costmap_initial(base: u32) -> f32 {
    return 0.0f;
}

fn costmap_cell(width: u32, i: u32, j: u32) -> f32 {
    return device_data[mppi_device_base + j * width + i];
}

fn costmap_lookup(base: u32, x: f32, y: f32) -> f32 {
    let map = CostmapData_load(base);
    let dx = x - map.origin[0];
    let dy = y - map.origin[1];
    let c = map.cos;
    let s = map.sin;
    let gx = (c * dx + s * dy) * map.inv_resolution;
    let gy = (c * dy - s * dx) * map.inv_resolution;
    let w = map.size[0];
    let h = map.size[1];
    if !(gx >= 0.0f && gy >= 0.0f && gx < w && gy < h) {
        return map.outside;
    }
    let cx = clamp(gx - 0.5f, 0.0f, w - 1.0f);
    let cy = clamp(gy - 0.5f, 0.0f, h - 1.0f);
    let x0 = floor(cx);
    let y0 = floor(cy);
    let fx = cx - x0;
    let fy = cy - y0;
    let width = u32(w);
    let i0 = u32(x0);
    let j0 = u32(y0);
    let i1 = min(i0 + 1u, width - 1u);
    let j1 = min(j0 + 1u, u32(h) - 1u);
    let bottom = (1.0f - fx) * costmap_cell(width, i0, j0) + fx * costmap_cell(width, i1, j0);
    let top = (1.0f - fx) * costmap_cell(width, i0, j1) + fx * costmap_cell(width, i1, j1);
    return (1.0f - fy) * bottom + fy * top;
}

fn costmap_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    return acc + costmap_lookup(base, x[0], x[1]);
}

fn costmap_terminal(base: u32, x: State, acc: f32) -> f32 {
    return acc;
}

fn costmap_finish(base: u32, acc: f32) -> f32 {
    return acc * CostmapData_load(base).weight;
}
