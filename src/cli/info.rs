//! `auger info`: the adapters wgpu sees and what `--backend auto` would use.

use anyhow::Result;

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
    if json {
        let v = serde_json::json!({
            "adapters": adapters,
            "gpu_backend_adapter": chosen.as_ref().ok().map(|c| &c.adapter),
            "auto": auto,
            "cpu_threads": cores,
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
    println!("--backend auto uses: {auto}");
    println!("cpu backend: {cores} threads");
    Ok(())
}
