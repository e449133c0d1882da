//! The WGSL step against the Rust step (as vello's compare_gpu_cpu tests do): the generator's bits, every
//! observable of the same instances, the time series, and a sweep's recommendation. On lavapipe
//! in CI; skipped with a reason where no adapter exists (failed when AUGER_REQUIRE_GPU=1).

mod common;

use auger::backend::gpu::layout::{loop_headers_per_step, DeviceLayout, SOFTWARE_LOOP_BUDGET};
use auger::backend::gpu::{rng_check, GpuContext, GpuStepper, RunOptions};
use auger::backend::Engine;
use auger::low_level::rng;
use auger::low_level::setup::Tables;
use auger::model::hole::HoleShape;
use auger::model::instance::InstanceParams;
use auger::model::params::BitLaw;
use auger::observe::Observables;
use auger::Params;
use common::gpu_or_skip;

/// Every observable of one instance, by name, with the absolute floor below which two values
/// count as equal (a quantity that is zero on one side is compared against this).
fn observables(o: &Observables) -> Vec<(String, f64, f64)> {
    let mut v = vec![];
    for (i, p) in o.points.iter().enumerate() {
        let n = |s: &str| format!("point {} {s}", i + 1);
        v.push((n("max radius mm"), p.max_radius_mm, 1e-3));
        v.push((n("mean radius mm"), p.mean_radius_mm, 1e-3));
        v.push((n("radius variance mm2"), p.radius_variance_mm2, 1e-3));
        v.push((
            n("peak axial velocity mm/s"),
            p.peak_axial_velocity_mm_s,
            1e-3,
        ));
        v.push((n("axial frequency Hz"), p.axial_frequency_hz, 1.0));
        v.push((n("impacts"), p.impacts, 2.0));
        v.push((n("contact fraction"), p.contact_fraction, 2e-3));
        v.push((n("peak normal force N"), p.peak_normal_force_n, 1.0));
    }
    v.push(("max radius anywhere mm".into(), o.max_radius_any_mm, 1e-3));
    v.push(("max penetration mm".into(), o.max_penetration_mm, 1e-3));
    v.push((
        "bit speed fluctuation".into(),
        o.bit_speed_fluctuation,
        1e-4,
    ));
    v.push(("min bit speed ratio".into(), o.min_bit_speed_ratio, 1e-4));
    v.push(("bit bounce fraction".into(), o.bit_bounce_fraction, 2e-3));
    v.push(("mean feed friction N".into(), o.mean_feed_friction_n, 1.0));
    v.push((
        "mean total normal force N".into(),
        o.mean_total_normal_force_n,
        1.0,
    ));
    v.push(("mean bit offset x mm".into(), o.mean_bit_offset_x_mm, 1e-3));
    v.push(("mean bit offset z mm".into(), o.mean_bit_offset_z_mm, 1e-3));
    v.push(("mean bit tilt x mrad".into(), o.mean_bit_tilt_x_mrad, 1e-3));
    v.push(("mean bit tilt z mrad".into(), o.mean_bit_tilt_z_mrad, 1e-3));
    v
}

/// Every other case in a curved hole (the drill-ahead model's wall): a tortuous one, waving 15
/// mm up and down every 8 m and 10 mm sideways every 11 m, so the rod is forced on the wall.
fn curved_holes(tables: &Tables<f32>, cases: usize) -> Vec<HoleShape> {
    (0..cases)
        .map(|k| {
            if k % 2 == 1 {
                let wave = |amplitude: f64, length: f64, y: f64| {
                    amplitude * (std::f64::consts::TAU * y / length).sin()
                };
                HoleShape::along(&tables.rod.node_y, |y| {
                    (wave(0.01, 11.0, y), wave(0.015, 8.0, y))
                })
            } else {
                HoleShape::straight(tables.nodes)
            }
        })
        .collect()
}

/// Seeds × hardness × stabilizers on one rod (these differ only in InstanceParams).
fn cases(base: &Params) -> Vec<InstanceParams> {
    cases_perturbed(base, 0.0)
}

/// `cases` with every hardness moved by `relative`, for the twins that measure how far each
/// observable moves under a perturbation of f32 rounding's size.
fn cases_perturbed(base: &Params, relative: f64) -> Vec<InstanceParams> {
    let mut out = vec![];
    for (k, (seed, f, spacing)) in [1u64, 7, 42]
        .iter()
        .flat_map(|&s| {
            [4.65, 2.7]
                .iter()
                .flat_map(move |&f| [None, Some(4.0)].map(move |sp| (s, f, sp)))
        })
        .enumerate()
    {
        let mut p = base.clone();
        p.hardness_f = f * (1.0 + relative);
        p.stabilizer_spacing_m = spacing;
        p.validate().unwrap();
        out.push(InstanceParams::new(&p, seed, k as u32));
    }
    out
}

fn generator_gives_the_same_bits_on_both_sides() {
    let Some(gpu) = gpu_or_skip("generator_gives_the_same_bits_on_both_sides") else {
        return;
    };
    let mut inputs = vec![];
    for k in 0..512u32 {
        let seed = (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xFFFF_0000_1234;
        inputs.push((
            seed,
            k * 7919,
            rng::stream::PICK_BASE + k % 6,
            k.wrapping_mul(2_654_435_761),
        ));
    }
    inputs.push((u64::MAX, u32::MAX, u32::MAX, u32::MAX));
    inputs.push((0, 0, 0, 0));
    let device = rng_check::device_blocks(&gpu.ctx, &inputs).unwrap();
    let mut worst_normal = 0.0f32;
    for (&(seed, inst, stream, counter), (words, normal)) in inputs.iter().zip(&device) {
        let host = rng::block(seed, inst, stream, counter);
        assert_eq!(
            *words, host,
            "Philox block for {seed:#x}/{inst}/{stream}/{counter}"
        );
        let host_normal = rng::normal_f32(host[0], host[1]);
        worst_normal = worst_normal.max((normal - host_normal).abs());
    }
    // The words are exact; the normal goes through log and cos, which WGSL allows a few ulp.
    println!("worst |normal_gpu − normal_cpu| = {worst_normal:e}");
    assert!(worst_normal < 1e-4, "normals differ by {worst_normal}");
}

/// The tolerance: both sides run the same f32 operations, so they differ by the device's
/// rounding of sqrt, division, sin, cos and log (a few ulp, WGSL's allowance) and by any fused
/// multiply-add, i.e. 1e-7 relative per operation. The f32 step stays within 0.23 % of the f64
/// step over 3 s (tests/verification_dynamics.rs), which bounds how far perturbations of that
/// size grow through these dynamics; 1 % relative (with the per-quantity floors above for values
/// near zero and for counts) leaves a margin of four over that.
const RELATIVE_TOLERANCE: f64 = 0.01;

fn gpu_and_cpu_agree_on_every_observable() {
    let Some(gpu) = gpu_or_skip("gpu_and_cpu_agree_on_every_observable") else {
        return;
    };
    let base = common::short_rod(1.5, 1.0);
    let tables = Tables::<f32>::new(&base);
    let params = cases(&base);
    let holes = curved_holes(&tables, params.len());
    let cpu = Engine::cpu(0)
        .run_in_holes(&tables, &params, &holes, &auger::progress::Stage::quiet())
        .unwrap();
    let run = gpu
        .run_in_holes(
            &tables,
            &params,
            &holes,
            &RunOptions::default(),
            &auger::progress::Stage::quiet(),
        )
        .unwrap();
    // Batches of 4 lanes carry each rod's hole with it: the same bits as one batch.
    let small = gpu
        .run_in_holes(
            &tables,
            &params,
            &holes,
            &RunOptions {
                max_lanes: Some(4),
                ..Default::default()
            },
            &auger::progress::Stage::quiet(),
        )
        .unwrap();
    assert!(small.batches > 1);
    assert_eq!(
        small.observables, run.observables,
        "batches of 4 against one"
    );
    // The curved holes are felt: each curved case differs from the same rod in a straight hole
    // by far more than the tolerance in some observables, so agreeing there tests the wall.
    let straight = Engine::cpu(0)
        .run(&tables, &params, &auger::progress::Stage::quiet())
        .unwrap();
    for k in (1..params.len()).step_by(2) {
        let changed: Vec<String> = observables(&cpu[k])
            .into_iter()
            .zip(observables(&straight[k]))
            .filter(|((_, x, floor), (_, y, _))| (x - y).abs() > 0.05 * x.abs().max(*floor))
            .map(|((name, x, _), (_, y, _))| format!("{name} {y:.3} -> {x:.3}"))
            .collect();
        println!("case {k}, curved against straight: {}", changed.join("; "));
        assert!(
            changed.len() >= 3,
            "case {k}: the curved hole changed only {changed:?}"
        );
    }
    // A zero-crossing count over the 0.5 s window moves by a crossing under a 10⁻⁶ change of
    // hardness on the CPU alone in the curved holes: the twins widen the tolerance there only.
    let twins = |tables: &Tables<f32>, base: &Params| -> Vec<Vec<Observables>> {
        [1e-7, -1e-7, 1e-6, -1e-6, 1e-5, -1e-5]
            .iter()
            .map(|&r| {
                Engine::cpu(0)
                    .run_in_holes(
                        tables,
                        &cases_perturbed(base, r),
                        &holes,
                        &auger::progress::Stage::quiet(),
                    )
                    .unwrap()
            })
            .collect()
    };
    let worst = assert_agree_within(&cpu, &run.observables, &twins(&tables, &base));
    println!(
        "{} instances, worst relative difference {:.2e} ({})",
        params.len(),
        worst.0,
        worst.1
    );
    // The explicit friction of the builds before (the chains' shared factor, integrate_system)
    // is a twin too.
    let mut explicit = base.clone();
    explicit.implicit_friction = false;
    let explicit_tables = Tables::<f32>::new(&explicit);
    let cpu = Engine::cpu(0)
        .run_in_holes(
            &explicit_tables,
            &params,
            &holes,
            &auger::progress::Stage::quiet(),
        )
        .unwrap();
    let run = gpu
        .run_in_holes(
            &explicit_tables,
            &params,
            &holes,
            &RunOptions::default(),
            &auger::progress::Stage::quiet(),
        )
        .unwrap();
    let worst = assert_agree_within(&cpu, &run.observables, &twins(&explicit_tables, &explicit));
    println!(
        "explicit friction: worst relative difference {:.2e} ({})",
        worst.0, worst.1
    );
}

/// Every bit–coal law on both sides (bit.rs and WGSL's `bit_forces`; the default `depth_of_cut`
/// is the other tests' law): the same cases as `gpu_and_cpu_agree_on_every_observable` in
/// straight holes. Each law is felt: it differs from `depth_of_cut` by far more than the
/// tolerance in some observables of every case.
fn every_bit_law_agrees_on_both_backends() {
    let Some(gpu) = gpu_or_skip("every_bit_law_agrees_on_both_backends") else {
        return;
    };
    let quiet = auger::progress::Stage::quiet();
    let run_law = |law: BitLaw| {
        let mut base = common::short_rod(1.5, 1.0);
        base.bit_law = law;
        let tables = Tables::<f32>::new(&base);
        let cpu = Engine::cpu(0).run(&tables, &cases(&base), &quiet).unwrap();
        let run = gpu
            .run(&tables, &cases(&base), &RunOptions::default(), &quiet)
            .unwrap();
        let twins: Vec<Vec<Observables>> = [1e-7, -1e-7, 1e-6, -1e-6]
            .iter()
            .map(|&r| {
                Engine::cpu(0)
                    .run(&tables, &cases_perturbed(&base, r), &quiet)
                    .unwrap()
            })
            .collect();
        let worst = assert_agree_within(&cpu, &run.observables, &twins);
        println!(
            "{}: worst relative difference {:.2e} ({})",
            law.name(),
            worst.0,
            worst.1
        );
        cpu
    };
    let reference = run_law(BitLaw::DepthOfCut);
    for law in [BitLaw::Prescribed, BitLaw::Rate] {
        let cpu = run_law(law);
        for (k, (a, b)) in cpu.iter().zip(&reference).enumerate() {
            let changed = observables(a)
                .into_iter()
                .zip(observables(b))
                .filter(|((_, x, floor), (_, y, _))| (x - y).abs() > 0.05 * x.abs().max(*floor))
                .count();
            assert!(
                changed >= 3,
                "case {k}: {} differs from depth_of_cut in only {changed} observables",
                law.name()
            );
        }
    }
}

/// Every observable of every instance within the tolerance (the worst: relative, where), each
/// observable's tolerance widened to three times how far it moves on the
/// CPU when the instance's hardness moves by 10⁻⁷ to 10⁻⁵ (`twins`, runs of the same
/// instances so perturbed), where that is more than the tolerance: near the buckling load a
/// peak moves by about 1 % under a perturbation of f32 rounding's size, so the two backends'
/// roundings may part by as much.
fn assert_agree_within(
    cpu: &[Observables],
    gpu: &[Observables],
    twins: &[Vec<Observables>],
) -> (f64, String) {
    assert_eq!(cpu.len(), gpu.len());
    let mut worst = (0.0f64, String::new());
    for (k, (c, g)) in cpu.iter().zip(gpu).enumerate() {
        let mut drift = vec![0.0f64; observables(c).len()];
        for twin in twins {
            for (d, ((_, x, floor), (_, y, _))) in drift
                .iter_mut()
                .zip(observables(c).into_iter().zip(observables(&twin[k])))
            {
                *d = d.max((x - y).abs() / x.abs().max(floor));
            }
        }
        for (((name, x, floor), (_, y, _)), drift) in
            observables(c).into_iter().zip(observables(g)).zip(drift)
        {
            let diff = (x - y).abs();
            let rel = diff / x.abs().max(floor) / (3.0 * drift / RELATIVE_TOLERANCE).max(1.0);
            if rel > worst.0 {
                worst = (rel, format!("case {k} {name}: cpu {x} gpu {y}"));
            }
            assert!(
                diff <= floor || rel <= RELATIVE_TOLERANCE,
                "case {k} {name}: cpu {x}, gpu {y} (relative {rel:.2e})"
            );
        }
    }
    worst
}

/// The axial compression's geometric stiffness on both sides (geometric.rs and WGSL's
/// `geometric_forces`): coal at f = 2.7 and 3.7, whose weight on bit stays under the rod's
/// Dawson–Paslay load, with and without stabilizers, straight and curved holes. The term is
/// felt (each case differs from the plain beam by far more than the tolerance somewhere).
fn gpu_and_cpu_agree_with_the_geometric_stiffness() {
    let Some(gpu) = gpu_or_skip("gpu_and_cpu_agree_with_the_geometric_stiffness") else {
        return;
    };
    let mut base = common::short_rod(1.5, 1.0);
    base.geometric_stiffness = true;
    let tables = Tables::<f32>::new(&base);
    let mut plain_base = base.clone();
    plain_base.geometric_stiffness = false;
    let plain_tables = Tables::<f32>::new(&plain_base);
    // Three of each of the four (hardness, stabilizers) pairs, every other one in a curved hole.
    let instances = |relative: f64| -> Vec<InstanceParams> {
        (0..12)
            .map(|k| {
                let mut p = base.clone();
                p.hardness_f = [2.7, 3.7][k % 2] * (1.0 + relative);
                p.stabilizer_spacing_m = [None, Some(4.0)][(k / 2) % 2];
                p.validate().unwrap();
                InstanceParams::new(&p, 3 + k as u64, k as u32)
            })
            .collect()
    };
    let params = instances(0.0);
    let holes = curved_holes(&tables, params.len());
    let cpu = Engine::cpu(0)
        .run_in_holes(&tables, &params, &holes, &auger::progress::Stage::quiet())
        .unwrap();
    let plain = Engine::cpu(0)
        .run_in_holes(
            &plain_tables,
            &params,
            &holes,
            &auger::progress::Stage::quiet(),
        )
        .unwrap();
    for (k, (on, off)) in cpu.iter().zip(&plain).enumerate() {
        let changed = observables(on)
            .into_iter()
            .zip(observables(off))
            .filter(|((_, x, floor), (_, y, _))| (x - y).abs() > 0.05 * x.abs().max(*floor))
            .count();
        assert!(
            changed >= 3,
            "case {k}: the geometric stiffness changed only {changed} observables"
        );
    }
    let run = gpu
        .run_in_holes(
            &tables,
            &params,
            &holes,
            &RunOptions::default(),
            &auger::progress::Stage::quiet(),
        )
        .unwrap();
    let twins: Vec<Vec<Observables>> = [1e-7, -1e-7, 1e-6, -1e-6, 1e-5, -1e-5]
        .iter()
        .map(|&r| {
            Engine::cpu(0)
                .run_in_holes(
                    &tables,
                    &instances(r),
                    &holes,
                    &auger::progress::Stage::quiet(),
                )
                .unwrap()
        })
        .collect();
    let worst = assert_agree_within(&cpu, &run.observables, &twins);
    println!(
        "geometric stiffness (tolerance widened to 3× the twins' spread): {} instances, worst relative difference {:.2e} ({})",
        params.len(),
        worst.0,
        worst.1
    );
}

/// A hole shorter than the rod (`hole_depth_m` = 40 m of the 48.2): no wall, wall friction or
/// stabilizer contact in the 8.2 m from the chuck on either side (contact.rs and WGSL's
/// `contact_surface`). In a 10 mm clearance the rod in a full hole touches there, so each case
/// differs from its full-hole twin by far more than the tolerance somewhere, and agreeing tests
/// the span. Under §3's `prescribed` bit law: the span is the wall's question, and in so narrow
/// a hole the `depth_of_cut` law's regenerative bit makes some of these rods' peaks move by
/// several per cent under f32 rounding, which the hardness twins do not capture.
fn gpu_and_cpu_agree_with_a_free_span() {
    let Some(gpu) = gpu_or_skip("gpu_and_cpu_agree_with_a_free_span") else {
        return;
    };
    let mut full = common::short_rod(1.5, 1.0);
    full.bit_law = BitLaw::Prescribed;
    full.clearance_m = 0.01;
    full.stabilizer_oversize_m = 0.004;
    let mut base = full.clone();
    base.hole_depth_m = Some(40.0);
    let tables = Tables::<f32>::new(&base);
    assert_eq!(tables.outside_nodes, 7);
    let params = cases(&base);
    let cpu = Engine::cpu(0)
        .run(&tables, &params, &auger::progress::Stage::quiet())
        .unwrap();
    let in_full = Engine::cpu(0)
        .run(
            &Tables::<f32>::new(&full),
            &cases(&full),
            &auger::progress::Stage::quiet(),
        )
        .unwrap();
    for (k, (short, long)) in cpu.iter().zip(&in_full).enumerate() {
        let changed = observables(short)
            .into_iter()
            .zip(observables(long))
            .filter(|((_, x, floor), (_, y, _))| (x - y).abs() > 0.05 * x.abs().max(*floor))
            .count();
        assert!(
            changed >= 3,
            "case {k}: the free span changed only {changed} observables"
        );
        // The points at 4 and 8 m stand outside the hole.
        for point in &short.points[..2] {
            assert_eq!(point.contact_fraction, 0.0, "case {k}");
            assert_eq!(point.peak_normal_force_n, 0.0, "case {k}");
        }
    }
    let run = gpu
        .run(
            &tables,
            &params,
            &RunOptions::default(),
            &auger::progress::Stage::quiet(),
        )
        .unwrap();
    for (k, o) in run.observables.iter().enumerate() {
        for point in &o.points[..2] {
            assert_eq!(point.contact_fraction, 0.0, "gpu case {k}");
            assert_eq!(point.peak_normal_force_n, 0.0, "gpu case {k}");
        }
    }
    let twins: Vec<Vec<Observables>> = [1e-7, -1e-7, 1e-6, -1e-6, 1e-5, -1e-5]
        .iter()
        .map(|&r| {
            Engine::cpu(0)
                .run(
                    &tables,
                    &cases_perturbed(&base, r),
                    &auger::progress::Stage::quiet(),
                )
                .unwrap()
        })
        .collect();
    let worst = assert_agree_within(&cpu, &run.observables, &twins);
    println!(
        "free span: {} instances, worst relative difference {:.2e} ({})",
        params.len(),
        worst.0,
        worst.1
    );
}

fn dispatch_chunking_and_batch_size_do_not_change_gpu_results() {
    let Some(gpu) = gpu_or_skip("dispatch_chunking_and_batch_size_do_not_change_gpu_results")
    else {
        return;
    };
    let base = common::short_rod(0.3, 0.1);
    let tables = Tables::<f32>::new(&base);
    let params: Vec<InstanceParams> = cases(&base).into_iter().cycle().take(70).collect();
    let adaptive = gpu
        .run(
            &tables,
            &params,
            &RunOptions::default(),
            &auger::progress::Stage::quiet(),
        )
        .unwrap();
    let one_step = RunOptions {
        steps_per_dispatch: Some(1),
        max_lanes: Some(64),
        ..Default::default()
    };
    let small = gpu
        .run(
            &tables,
            &params,
            &one_step,
            &auger::progress::Stage::quiet(),
        )
        .unwrap();
    assert_eq!(small.batches, 2, "70 instances in batches of 64");
    assert_eq!(small.dispatches, 2 * tables.steps as usize);
    assert!(adaptive.dispatches < small.dispatches);
    // Each lane's arithmetic is the same whatever the dispatch boundaries: bit for bit.
    assert_eq!(adaptive.observables, small.observables);
}

/// The tuning sweep's configurations give the default's bits: each invocation steps its own
/// instance whatever its workgroup, and the dispatch boundaries never enter the arithmetic.
fn the_launch_configuration_does_not_change_gpu_results() {
    use auger::backend::gpu::tuning::GpuTuning;
    let Some(gpu) = gpu_or_skip("the_launch_configuration_does_not_change_gpu_results") else {
        return;
    };
    let base = common::short_rod(0.3, 0.1);
    let tables = Tables::<f32>::new(&base);
    // 70 instances: a partial last workgroup at every size.
    let params: Vec<InstanceParams> = cases(&base).into_iter().cycle().take(70).collect();
    let run = |stepper: &GpuStepper| {
        stepper
            .run(
                &tables,
                &params,
                &RunOptions::default(),
                &auger::progress::Stage::quiet(),
            )
            .unwrap()
    };
    let reference = run(&gpu);
    assert_eq!(gpu.tuning, GpuTuning::default());
    for (workgroup_size, steps_per_dispatch) in [(32, Some(16)), (128, None), (256, Some(7))] {
        let tuning = GpuTuning {
            workgroup_size,
            steps_per_dispatch,
        };
        let tuned = GpuStepper::with_tuning(GpuContext::new().unwrap(), tuning).unwrap();
        let got = run(&tuned);
        if let Some(s) = steps_per_dispatch {
            // Within llvmpipe's loop limiter, which caps a dispatch's steps.
            let cap = if tuned.ctx.adapter.software {
                let per_step = loop_headers_per_step(&DeviceLayout::new(&tables).config);
                (SOFTWARE_LOOP_BUDGET / per_step) as u32
            } else {
                u32::MAX
            };
            assert_eq!(
                got.dispatches,
                tables.steps.div_ceil(s.min(cap)) as usize,
                "{tuning:?}"
            );
        }
        assert_eq!(got.lanes_per_batch % workgroup_size, 0, "{tuning:?}");
        assert_eq!(got.observables, reference.observables, "{tuning:?}");
    }
    // A size the adapter cannot launch is refused by name, before any pipeline is built.
    let refused = GpuStepper::with_tuning(
        GpuContext::new().unwrap(),
        GpuTuning {
            workgroup_size: 48,
            steps_per_dispatch: None,
        },
    );
    let Err(e) = refused else {
        panic!("a workgroup of 48 was accepted")
    };
    assert!(e.to_string().contains("workgroup_size"), "{e}");
}

fn gpu_time_series_follows_the_cpu_one() {
    let Some(gpu) = gpu_or_skip("gpu_time_series_follows_the_cpu_one") else {
        return;
    };
    let mut p = Params::paper();
    p.duration_s = 1.2;
    let engine = Engine::Gpu(Box::new(gpu));
    let g = auger::simulate::simulate(&p, 3, 20, &engine).unwrap();
    let c = auger::simulate::simulate(&p, 3, 20, &Engine::cpu(1)).unwrap();
    assert_eq!(g.samples.len(), c.samples.len());
    assert_eq!(g.samples.len(), (p.steps() / 20) as usize);
    // Each column (point, quantity) is compared on the scale of its own signal, its largest
    // magnitude over the run, so zero crossings do not blow up a relative error.
    let points = p.measure_points_m.len();
    let mut scale = vec![[0.0f64; 4]; points];
    for s in &c.samples {
        for (k, v) in s.points.iter().enumerate() {
            for q in 0..4 {
                scale[k][q] = scale[k][q].max(v[q].abs());
            }
        }
    }
    let mut worst = 0.0f64;
    for (a, b) in g.samples.iter().zip(&c.samples) {
        assert_eq!(a.time_s, b.time_s);
        for (k, (pa, pb)) in a.points.iter().zip(&b.points).enumerate() {
            for q in 0..4 {
                let rel = (pa[q] - pb[q]).abs() / scale[k][q].max(1e-9);
                worst = worst.max(rel);
                assert!(
                    rel < RELATIVE_TOLERANCE,
                    "t = {}, point {}, column {q}: gpu {}, cpu {}",
                    a.time_s,
                    k + 1,
                    pa[q],
                    pb[q]
                );
            }
        }
        assert!((a.bit_speed_ratio - b.bit_speed_ratio).abs() < 1e-3);
    }
    println!("time series: worst relative difference {worst:.2e}");
}

const SPACING_SWEEP: &str = r#"
[sweep]
instances = 4
seed = 5
[overrides]
duration_s = 1.5
[random.clearance_m]
dist = "uniform"
low = 0.048
high = 0.052
[grid]
hardness_f = [4.65, 2.7]
stabilizer_spacing_m = [4.0, 8.0, "none"]
[spacing_study]
radius_limit_mm = 25.0
target_probability = 0.25
"#;

/// Every rod of `plan` on the CPU and on `gpu`.
fn every_rod_on_both(
    plan: &auger::sweep::SweepPlan,
    gpu: auger::backend::gpu::GpuStepper,
) -> (Vec<auger::InstanceRecord>, Vec<auger::InstanceRecord>) {
    let run = |engine: &Engine| {
        let all = 0..plan.total_instances();
        auger::sweep::run::run_range(plan, all, engine, &auger::progress::Stage::quiet()).unwrap()
    };
    (run(&Engine::cpu(0)), run(&Engine::Gpu(Box::new(gpu))))
}

fn a_sweep_on_the_gpu_recommends_the_same_spacings_as_on_the_cpu() {
    use auger::sweep::results::ensemble::analyse;
    use auger::sweep::{plan::SweepPlan, schema::parse};
    let Some(gpu) = gpu_or_skip("a_sweep_on_the_gpu_recommends_the_same_spacings_as_on_the_cpu")
    else {
        return;
    };
    let plan = SweepPlan::new(parse(SPACING_SWEEP, "test").unwrap()).unwrap();
    let (cpu, gpu_records) = every_rod_on_both(&plan, gpu);
    let json = |r| serde_json::to_value(analyse(&plan, r)).unwrap();
    let (a, b) = (json(&cpu), json(&gpu_records));
    for (x, y) in cpu.iter().zip(&gpu_records) {
        assert_eq!(x.drawn, y.drawn);
        let (rx, ry) = (
            x.observables.max_radius_any_mm,
            y.observables.max_radius_any_mm,
        );
        assert!((rx - ry).abs() <= RELATIVE_TOLERANCE * rx.abs().max(1e-3));
    }
    let (sa, sb) = (spacing_decisions(&a), spacing_decisions(&b));
    assert_eq!(sa.len(), 2);
    assert_eq!(sa, sb, "recommended spacings, cpu vs gpu");
}

/// Each spacing study's exceedances, recommendation and jump rule, as results.json has them.
fn spacing_decisions(v: &serde_json::Value) -> Vec<[serde_json::Value; 3]> {
    v["spacing_study"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            println!(
                "f = {}: exceedance {} → recommended {}, jump rule {}",
                s["hardness_f"],
                s["exceedance_probability"],
                s["recommended_spacing_m"],
                s["jump_rule_spacing_m"]
            );
            [
                "exceedance_probability",
                "recommended_spacing_m",
                "jump_rule_spacing_m",
            ]
            .map(|k| s[k].clone())
        })
        .collect()
}

fn the_sweep_command_on_the_gpu_backend_matches_the_cpu_backend() {
    if gpu_or_skip("the_sweep_command_on_the_gpu_backend_matches_the_cpu_backend").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let run_with = |backend: &str, tag: &str, extra: &[&str]| {
        let out_dir = dir.path().join(format!("{backend}{tag}"));
        let out = common::auger()
            .args(["sweep", "sweeps/smoke.toml", "--backend", backend, "--out"])
            .arg(&out_dir)
            .args(extra)
            .output()
            .unwrap();
        common::assert_ok(&out);
        let stdout = String::from_utf8_lossy(&out.stdout).to_string();
        let text = std::fs::read_to_string(out_dir.join("results.json")).unwrap();
        (
            stdout,
            serde_json::from_str::<serde_json::Value>(&text).unwrap(),
        )
    };
    let run = |backend: &str| run_with(backend, "", &[]);
    let (_, cpu) = run("cpu");
    let (_, gpu) = run("gpu");
    // The GPU's read-back streams to the table chunk by chunk: 7 chunks give one chunk's bytes.
    let (_, chunked) = run_with("gpu", "-chunked", &["--checkpoint-every", "5"]);
    assert_eq!(gpu, chunked, "results.json of 7 chunks vs 1 on the GPU");
    assert_eq!(
        std::fs::read(dir.path().join("gpu/instances.parquet")).unwrap(),
        std::fs::read(dir.path().join("gpu-chunked/instances.parquet")).unwrap()
    );
    assert_eq!(spacing_decisions(&cpu), spacing_decisions(&gpu));
    for (a, b) in cpu["groups"]
        .as_array()
        .unwrap()
        .iter()
        .zip(gpu["groups"].as_array().unwrap())
    {
        for (x, y) in a["max_radius_mm"]["mean"]
            .as_array()
            .unwrap()
            .iter()
            .zip(b["max_radius_mm"]["mean"].as_array().unwrap())
        {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (x - y).abs() <= RELATIVE_TOLERANCE * x.abs(),
                "cpu {x}, gpu {y}"
            );
        }
    }
}

fn gpu_and_cpu_flag_the_same_diverged_instances() {
    let Some(gpu) = gpu_or_skip("gpu_and_cpu_flag_the_same_diverged_instances") else {
        return;
    };
    let p = common::short_rod(0.6, 0.2);
    let tables = Tables::<f32>::new(&p);
    // Instances 1 and 3 on a wall 2500 times too stiff: their state leaves its bounds early.
    let mut stiff = p.clone();
    stiff.wall_stiffness_per_hardness_n_per_m = 1.0e10;
    let params: Vec<InstanceParams> = (0..4)
        .map(|i| InstanceParams::new(if i % 2 == 1 { &stiff } else { &p }, 3, i))
        .collect();
    let cpu = Engine::cpu(1)
        .run(&tables, &params, &auger::progress::Stage::quiet())
        .unwrap();
    let run = gpu
        .run(
            &tables,
            &params,
            &RunOptions::default(),
            &auger::progress::Stage::quiet(),
        )
        .unwrap();
    for (i, (c, g)) in cpu.iter().zip(&run.observables).enumerate() {
        println!(
            "instance {i}: cpu diverged at {:?}, gpu at {:?}",
            c.diverged_at_s, g.diverged_at_s
        );
        assert_eq!(c.diverged(), i % 2 == 1, "cpu, instance {i}");
        assert_eq!(g.diverged(), i % 2 == 1, "gpu, instance {i}");
    }
    // The healthy lanes are untouched by their diverged neighbours.
    let alone = Engine::cpu(1)
        .run(&tables, &params[..1], &auger::progress::Stage::quiet())
        .unwrap();
    assert_eq!(alone[0], cpu[0]);
}

/// A sensitivity sweep's indices on the GPU are the CPU's within f32 tolerance: the same design
/// points (drawn on the host) and outputs within the f32 agreement give indices within 0.01
/// (seen on lavapipe: within 1e-4).
fn sobol_indices_on_the_gpu_match_the_cpu() {
    use auger::sweep::results::sensitivity::{OutputEntry, OutputIndicesEntry, SensitivityResults};
    use auger::sweep::{plan::SweepPlan, schema::parse};
    let Some(gpu) = gpu_or_skip("sobol_indices_on_the_gpu_match_the_cpu") else {
        return;
    };
    let text = common::SMALL_SENSITIVITY_SWEEP;
    let plan = SweepPlan::new(parse(text, "sensitivity").unwrap()).unwrap();
    let (cpu, gpu_records) = every_rod_on_both(&plan, gpu);
    let (a, b) = (
        SensitivityResults::of(&plan, &cpu).unwrap(),
        SensitivityResults::of(&plan, &gpu_records).unwrap(),
    );
    let indices = |v: &SensitivityResults| -> Vec<OutputIndicesEntry> {
        v.grid_points[0]
            .outputs
            .iter()
            .map(|o| match o {
                OutputEntry::Indices(i) => i.clone(),
                OutputEntry::Refused { error, .. } => panic!("no indices: {error}"),
            })
            .collect()
    };
    for (x, y) in indices(&a).iter().zip(indices(&b)) {
        for (fx, fy) in x.factors.iter().zip(&y.factors) {
            for (k, p, q) in [("S1", fx.s1, fy.s1), ("ST", fx.st, fy.st)] {
                println!("{} {} {k}: cpu {p:.4} gpu {q:.4}", x.output, fx.factor);
                assert!((p - q).abs() < 0.01, "{} {} {k}", x.output, fx.factor);
            }
        }
    }
}

/// optimize-spacing decides the same spacings the same way on the GPU as on the CPU: its rods
/// agree within f32 tolerance, far from a radius limit set between their clusters.
fn optimize_spacing_on_the_gpu_matches_the_cpu() {
    use auger::sweep::optimize::{optimize, Optimize};
    use auger::sweep::{plan::SweepPlan, schema::parse};
    let Some(gpu) = gpu_or_skip("optimize_spacing_on_the_gpu_matches_the_cpu") else {
        return;
    };
    let text = common::optimize_small();
    let plan = SweepPlan::new(parse(&text, "optimize").unwrap()).unwrap();
    let opt = Optimize::of(&plan).unwrap();
    let decisions = |engine: &Engine| {
        let found = optimize(&plan, &opt, engine, &auger::progress::Quiet)
            .unwrap()
            .remove(0);
        let trials: Vec<_> = found
            .trials
            .iter()
            .map(|t| (t.spacing_m, t.rods, t.exceeding, t.decision))
            .collect();
        (found.recommended_spacing_m, trials)
    };
    let cpu = decisions(&Engine::cpu(0));
    let gpu = decisions(&Engine::Gpu(Box::new(gpu)));
    println!("cpu {cpu:?}\ngpu {gpu:?}");
    assert_eq!(cpu, gpu);
}

/// A stopping sweep stops at the same round on the GPU as on the CPU, with rods that agree.
fn a_stopping_sweep_on_the_gpu_stops_where_the_cpu_does() {
    use auger::sweep::stopping::{run, Stopping};
    use auger::sweep::{plan::SweepPlan, schema::parse};
    let Some(gpu) = gpu_or_skip("a_stopping_sweep_on_the_gpu_stops_where_the_cpu_does") else {
        return;
    };
    let text = format!(
        "[sweep]\ninstances = 8\nseed = 5\n{}[stopping]\nmean_relative_se = 0.004\nmax_instances = 64\nbatch = 8\n",
        common::SHORT_RODS
    );
    let plan = SweepPlan::new(parse(&text, "stopping").unwrap()).unwrap();
    let stop = Stopping::of(&plan.file, plan.base.measure_points_m.len())
        .unwrap()
        .unwrap();
    let go = |engine: &Engine| {
        run(
            &plan.file,
            &stop,
            engine,
            &auger::progress::Quiet,
            &mut |_, _, _| Ok(()),
        )
        .unwrap()
    };
    let (_, cpu, cpu_report) = go(&Engine::cpu(0));
    let (_, gpu_records, gpu_report) = go(&Engine::Gpu(Box::new(gpu)));
    let rounds = |r: &auger::sweep::stopping::StoppingReport| {
        r.rounds
            .iter()
            .map(|x| x.instances_per_group)
            .collect::<Vec<_>>()
    };
    println!(
        "cpu rounds {:?}, gpu rounds {:?}",
        rounds(&cpu_report),
        rounds(&gpu_report)
    );
    assert_eq!(rounds(&cpu_report), rounds(&gpu_report));
    assert_eq!(cpu_report.stopped_by, gpu_report.stopped_by);
    for (x, y) in cpu.iter().zip(&gpu_records) {
        assert_eq!((x.index, &x.drawn), (y.index, &y.drawn));
        let (rx, ry) = (
            x.observables.max_radius_any_mm,
            y.observables.max_radius_any_mm,
        );
        assert!((rx - ry).abs() <= RELATIVE_TOLERANCE * rx.abs().max(1e-3));
    }
}

/// A drill-ahead study on the GPU drills the CPU's holes: the same stops, depths within 1 %
/// (each section's vibration means enter the steering, so the f32 agreement carries through).
fn drill_ahead_on_the_gpu_drills_the_cpus_holes() {
    use auger::reproduce::field::{field_rod, FieldModel};
    let Some(gpu) = gpu_or_skip("drill_ahead_on_the_gpu_drills_the_cpus_holes") else {
        return;
    };
    let model = FieldModel {
        max_sections: 12,
        holes: 3,
        duration_s: 0.6,
        settle_s: 0.3,
        seed: 3,
        steps_per_section: 6,
        course: Default::default(),
        tilt_weight: auger::drill::steering::TiltWeight::Fixed(1.0),
        first_stabilizer_m: None,
    };
    let rod = field_rod(0.8631).unwrap();
    let layouts = [Some(4.0), None];
    let drill = |engine: &Engine| {
        model
            .drill(engine, &rod, 0.5, &layouts, &auger::progress::Quiet)
            .unwrap()
    };
    let cpu = drill(&Engine::cpu(0));
    let gpu = drill(&Engine::Gpu(Box::new(gpu)));
    let mut worst: f64 = 0.0;
    for (a, b) in cpu.iter().zip(&gpu) {
        for (x, y) in a.holes.iter().zip(&b.holes) {
            // χ = 0.5 steers hard enough that every hole leaves the seam within the 18 m.
            assert_eq!(
                x.stop,
                auger::drill::Stop::LeftSeam,
                "{:?} at {} m",
                x.stop,
                x.depth_m
            );
            assert_eq!(x.stop, y.stop);
            let diff = (x.depth_m - y.depth_m).abs();
            worst = worst.max(diff / x.depth_m);
            assert!(
                diff <= 0.01 * x.depth_m + 1e-3,
                "depth cpu {} gpu {}",
                x.depth_m,
                y.depth_m
            );
            for (p, q) in x.sections.iter().zip(&y.sections) {
                let f = (p.feed_friction_n - q.feed_friction_n).abs();
                assert!(f <= 1.0 || f <= RELATIVE_TOLERANCE * p.feed_friction_n.abs());
            }
        }
    }
    let depths: Vec<f64> = cpu
        .iter()
        .flat_map(|g| g.holes.iter().map(|h| h.depth_m))
        .collect();
    println!("drill-ahead: depths {depths:?}, worst relative difference {worst:.2e}");
}

/// A custom harness (libtest-mimic), so that without an adapter every test here reports as
/// *ignored*, with the reason printed once, instead of passing vacuously. With
/// AUGER_REQUIRE_GPU=1 (CI) they run anyway and fail in `gpu_or_skip`.
fn main() {
    use libtest_mimic::{Arguments, Trial};
    let args = Arguments::from_args();
    let required = std::env::var("AUGER_REQUIRE_GPU").as_deref() == Ok("1");
    let missing = auger::backend::gpu::GpuContext::new().err();
    if let (Some(why), false) = (&missing, required) {
        eprintln!(
            "gpu_agreement: every test ignored: no GPU adapter ({why}); set AUGER_REQUIRE_GPU=1 to make this a failure"
        );
    }
    let tests: &[(&str, fn())] = &[
        (
            "drill_ahead_on_the_gpu_drills_the_cpus_holes",
            drill_ahead_on_the_gpu_drills_the_cpus_holes,
        ),
        (
            "generator_gives_the_same_bits_on_both_sides",
            generator_gives_the_same_bits_on_both_sides,
        ),
        (
            "gpu_and_cpu_agree_on_every_observable",
            gpu_and_cpu_agree_on_every_observable,
        ),
        (
            "every_bit_law_agrees_on_both_backends",
            every_bit_law_agrees_on_both_backends,
        ),
        (
            "gpu_and_cpu_agree_with_the_geometric_stiffness",
            gpu_and_cpu_agree_with_the_geometric_stiffness,
        ),
        (
            "gpu_and_cpu_agree_with_a_free_span",
            gpu_and_cpu_agree_with_a_free_span,
        ),
        (
            "dispatch_chunking_and_batch_size_do_not_change_gpu_results",
            dispatch_chunking_and_batch_size_do_not_change_gpu_results,
        ),
        (
            "the_launch_configuration_does_not_change_gpu_results",
            the_launch_configuration_does_not_change_gpu_results,
        ),
        (
            "gpu_time_series_follows_the_cpu_one",
            gpu_time_series_follows_the_cpu_one,
        ),
        (
            "a_sweep_on_the_gpu_recommends_the_same_spacings_as_on_the_cpu",
            a_sweep_on_the_gpu_recommends_the_same_spacings_as_on_the_cpu,
        ),
        (
            "the_sweep_command_on_the_gpu_backend_matches_the_cpu_backend",
            the_sweep_command_on_the_gpu_backend_matches_the_cpu_backend,
        ),
        (
            "gpu_and_cpu_flag_the_same_diverged_instances",
            gpu_and_cpu_flag_the_same_diverged_instances,
        ),
        (
            "sobol_indices_on_the_gpu_match_the_cpu",
            sobol_indices_on_the_gpu_match_the_cpu,
        ),
        (
            "optimize_spacing_on_the_gpu_matches_the_cpu",
            optimize_spacing_on_the_gpu_matches_the_cpu,
        ),
        (
            "a_stopping_sweep_on_the_gpu_stops_where_the_cpu_does",
            a_stopping_sweep_on_the_gpu_stops_where_the_cpu_does,
        ),
    ];
    let trials = tests
        .iter()
        .map(|&(name, test)| {
            Trial::test(name, move || {
                test();
                Ok(())
            })
            .with_ignored_flag(missing.is_some() && !required)
        })
        .collect();
    let failed = libtest_mimic::run(&args, trials).has_failed();
    // Leave without the C exit handlers: Mesa's software driver tears its devices down there
    // while wgpu's are still being dropped, and now and then aborts the finished run with a
    // "double free" (seen once in five full runs); the results are already reported.
    use std::io::Write;
    let _ = std::io::stdout().flush();
    let _ = std::io::stderr().flush();
    // SAFETY: _exit ends the process at once; nothing of this process is used after it.
    unsafe { libc::_exit(if failed { 101 } else { 0 }) }
}
