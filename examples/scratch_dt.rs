use auger::backend::cpu::{Batch, Tables};
use auger::model::instance::InstanceParams;
use auger::Params;
fn run(p: &Params) -> Vec<(String, f64)> {
    let t = Tables::<f32>::new(p);
    let mut b = Batch::new(&t, vec![InstanceParams::new(p, 1, 0)]);
    b.run_with(p.steps(), |_| {});
    let o = b.observables().remove(0);
    let mut v = vec![("any".into(), o.max_radius_any_mm), ("pen".into(), o.max_penetration_mm), ("fluct".into(), o.bit_speed_fluctuation), ("minratio".into(), o.min_bit_speed_ratio), ("bounce".into(), o.bit_bounce_fraction), ("feed".into(), o.mean_feed_friction_n), ("normal".into(), o.mean_total_normal_force_n)];
    for (i, x) in o.points.iter().enumerate() {
        for (n, y) in [("rmax", x.max_radius_mm), ("rmean", x.mean_radius_mm), ("rvar", x.radius_variance_mm2), ("vpeak", x.peak_axial_velocity_mm_s), ("freq", x.axial_frequency_hz), ("imp", x.impacts), ("cf", x.contact_fraction), ("fn", x.peak_normal_force_n)] {
            v.push((format!("p{}{}", i + 1, n), y));
        }
    }
    v
}
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let spacing: Option<f64> = args.get(1).and_then(|s| s.parse().ok());
    let f: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(4.65);
    let dur: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(10.0);
    let dts: Vec<f64> = args[4].split(',').map(|s| s.parse().unwrap()).collect();
    let mut prev: Option<Vec<(String, f64)>> = None;
    for dt in dts {
        let mut p = Params::paper();
        p.stabilizer_spacing_m = spacing; p.hardness_f = f; if let Ok(kv) = std::env::var("SET") { for s in kv.split(";") { let (k, v) = s.split_once("=").unwrap(); p.set(k, v).unwrap(); } } p.duration_s = dur; p.dt_s = dt;
        let o = run(&p);
        if let Some(q) = &prev {
            let mut worst: Vec<(f64, String, f64, f64)> = o.iter().zip(q).map(|((n, a), (_, b))| ((a - b).abs() / b.abs().max(1e-9), n.clone(), *a, *b)).collect();
            worst.sort_by(|a, b| b.0.total_cmp(&a.0));
            println!("dt {dt:e} vs 2dt: worst {:?}", &worst[..4]);
        }
        prev = Some(o);
    }
}
