use auger::backend::cpu::{Batch, Tables};
use auger::model::instance::InstanceParams;
use auger::Params;
fn run<R: auger::real::Real>(p: &Params) {
    let t = Tables::<R>::new(p);
    let mut b = Batch::new(&t, vec![InstanceParams::new(p, 1, 0)]);
    b.run_with(p.steps(), |_| {});
    let o = &b.observables()[0];
    println!(
        "{}: {:?}",
        std::any::type_name::<R>(),
        o.points
            .iter()
            .map(|q| (q.max_radius_mm, q.peak_axial_velocity_mm_s))
            .collect::<Vec<_>>()
    );
}
fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let mut p = Params::paper();
    p.duration_s = 3.0;
    p.dt_s = args[0];
    run::<f32>(&p);
    run::<f64>(&p);
}
