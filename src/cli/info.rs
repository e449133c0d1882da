//! `auger info`: the adapters wgpu sees and what `--backend auto` would use.

use anyhow::Result;

use auger::backend::gpu::tuning::{self, GpuTuning};
use auger::backend::gpu::{list_adapters, GpuContext};

#[derive(clap::Args, Debug)]
pub struct InfoArgs {
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: InfoArgs) -> Result<()> {
    let json = a.json;
    let adapters = list_adapters();
    let chosen = GpuContext::new();
    let auto = match &chosen {
        Ok(c) if !c.adapter.software => format!("gpu: {}", c.adapter.label()),
        Ok(c) => format!("cpu (only a software adapter: {})", c.adapter.name),
        Err(e) => format!("cpu ({e})"),
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    // The launch configuration the GPU backend would use: a bad tuning file is this command's
    // error too, so that `info` is where a user checks it.
    let tuning = GpuTuning::from_env()?;
    let launch = tuning.unwrap_or_default();
    match &chosen {
        Ok(c) => launch.validate(&c.limits)?,
        Err(_) => launch.validate(&wgpu::Limits::default())?,
    }
    let tuning_source = match tuning {
        Some(_) => format!(
            "from {}={}",
            tuning::ENV,
            std::env::var(tuning::ENV).unwrap_or_default()
        ),
        None => format!("the default ({} unset)", tuning::ENV),
    };
    if json {
        let v = serde_json::json!({
            "adapters": adapters,
            "gpu_backend_adapter": chosen.as_ref().ok().map(|c| &c.adapter),
            "auto": auto,
            "cpu_threads": cores,
            "gpu_tuning": launch,
            "gpu_tuning_source": tuning_source,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    println!("wgpu adapters ({}):", adapters.len());
    for a in &adapters {
        println!(
            "  {:<40} backend {:<7} type {:<13} driver {} {}",
            a.name, a.backend, a.device_type, a.driver, a.driver_info
        );
    }
    match &chosen {
        Ok(c) => println!(
            "--backend gpu uses: {} (max storage binding {} MiB)",
            c.adapter.label(),
            c.limits.max_storage_buffer_binding_size >> 20
        ),
        Err(e) => println!("--backend gpu: unavailable ({e})"),
    }
    println!(
        "gpu step launch: workgroup {}, {} steps per dispatch, {tuning_source}",
        launch.workgroup_size,
        launch
            .steps_per_dispatch
            .map_or("adaptive".to_string(), |s| s.to_string())
    );
    println!("--backend auto uses: {auto}");
    println!("cpu backend: {cores} threads");
    Ok(())
}
