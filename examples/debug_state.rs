use auger::backend::cpu::{Batch, Tables};
use auger::backend::gpu::{GpuContext, GpuStepper, RunOptions};
use auger::model::instance::InstanceParams;
use auger::Params;
fn main() {
    let steps: u32 = std::env::args().nth(1).map_or(1, |s| s.parse().unwrap());
    let mut p = Params::paper();
    p.duration_s = 2.0;
    let t = Tables::<f32>::new(&p);
    let ip = vec![InstanceParams::new(&p, 1, 0)];
    let mut b = Batch::new(&t, ip.clone());
    for _ in 0..steps { b.step(); }
    let t64 = Tables::<f64>::new(&p);
    let mut b64 = Batch::new(&t64, ip.clone());
    for _ in 0..steps { b64.step(); }
    for (name, h32, h64) in [("torsion", &b.torsion, &b64.torsion), ("lat_z", &b.lateral_z, &b64.lateral_z), ("lat_x", &b.lateral_x, &b64.lateral_x)] {
        let w = h32.h[0].iter().zip(&h64.h[0]).map(|(a, c)| (*a as f64 - c).abs()).fold(0.0, f64::max);
        println!("cpu f32 vs f64 {name}: worst {w:e}");
    }
    let g = GpuStepper::new(GpuContext::new().unwrap()).unwrap();
    let run = g.run(&t, &ip, &RunOptions { steps: Some(steps), read_state: true, steps_per_dispatch: std::env::args().nth(2).map(|s| s.parse().unwrap()), ..Default::default() }, &|_| {}).unwrap();
    let c = run.layout_config;
    let lanes = c.lanes as usize;
    let row = |r: u32| run.state[r as usize * lanes];
    for j in 0..6u32 {
        println!("xi_prev[{j}] cpu {:e} gpu {:e}; xi_next cpu {:e} gpu {:e}", b.xi_prev[j as usize], row(c.xi_prev + j), b.xi_next[j as usize], row(c.xi_next + j));
    }
    println!("knot steps {} std {}", ip[0].perturbation_knot_steps, ip[0].perturbation_std);
    for (name, r, v) in [("normal", c.normal, &b.normal), ("pen", c.penetration, &b.penetration), ("omega", c.omega_pred, &b.omega_pred), ("vax", c.axial_speed_pred, &b.axial_speed_pred)] {
        let worst = (0..41u32).map(|i| ((v[i as usize] - row(r + i)).abs(), i)).fold((0.0f32, 0), |a, b| if b.0 > a.0 { b } else { a });
        println!("{name}: worst diff {:e} at node {} (cpu {:e} gpu {:e})", worst.0, worst.1, v[worst.1 as usize], row(r + worst.1));
        let line: Vec<String> = (30..30u32).map(|i| format!("{:.3e}/{:.3e}", v[i as usize], row(r + i))).collect();
        println!("{name} (cpu/gpu) nodes 30..: {}", line.join(" "));
    }
    let names = ["torsion", "axial", "lat_x", "lat_z"];
    let hs = [&b.torsion, &b.axial, &b.lateral_x, &b.lateral_z];
    for (k, h) in hs.iter().enumerate() {
        let s = c.systems[k];
        for slot in 0..3 {
            let mut worst = (0.0f32, 0usize, 0.0, 0.0);
            for i in 0..s.n as usize {
                let g = row(s.history + slot * s.n + i as u32);
                let cpu = h.h[slot as usize][i];
                let d = (g - cpu).abs();
                if d > worst.0 { worst = (d, i, cpu, g); }
            }
            println!("{} slot {slot}: worst |Δ| {:e} at {} (cpu {:e}, gpu {:e})", names[k], worst.0, worst.1, worst.2, worst.3);
        }
    }
}
#[allow(dead_code)]
fn unused() {}
