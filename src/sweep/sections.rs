//! Which command reads which sections of a sweep file: a section a command does not run is
//! refused in one line naming the command that does, instead of being ignored.

use crate::error::{Error, Result};
use crate::sweep::schema::SweepFile;

/// The commands that read a sweep file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reader {
    /// `auger sweep` and `auger slurm` (fixed, streamed, `[stopping]` and `[sensitivity]`
    /// sweeps).
    Sweep,
    /// `auger optimize-spacing`.
    OptimizeSpacing,
    /// `auger convergence` (rods per grid point, rerun at finer steps).
    Convergence,
}

/// Refuses a section of `file` that `reader` does not run, and a section it needs but lacks.
pub fn check(file: &SweepFile, reader: Reader) -> Result<()> {
    let foreign = |section: &str, runs_it: &str, here: &str| {
        Err(Error::invalid(
            section,
            "a section of this file",
            &format!("`{here}` does not run it; `{runs_it} FILE` does"),
        ))
    };
    match reader {
        Reader::Sweep => {
            if file.optimize.is_some() {
                return foreign("optimize", "auger optimize-spacing", "auger sweep");
            }
        }
        Reader::Convergence => {
            if file.optimize.is_some() {
                return foreign("optimize", "auger optimize-spacing", "auger convergence");
            }
            if file.sensitivity.is_some() {
                return foreign("sensitivity", "auger sweep", "auger convergence");
            }
        }
        Reader::OptimizeSpacing => {
            if file.stopping.is_some() {
                return foreign("stopping", "auger sweep", "auger optimize-spacing");
            }
            if file.sensitivity.is_some() {
                return foreign("sensitivity", "auger sweep", "auger optimize-spacing");
            }
            if file.spacing_study.is_none() {
                return Err(Error::invalid(
                    "spacing_study",
                    "missing",
                    "optimize-spacing decides on [spacing_study]'s radius_limit_mm and target_probability: give them",
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::schema::parse;

    const BASE: &str = "[sweep]\ninstances = 2\n";
    const OPTIMIZE: &str =
        "[optimize]\nmin_spacing_m = 2.0\nmax_spacing_m = 4.0\nresolution_m = 1.0\n";
    const STUDY: &str = "[spacing_study]\nradius_limit_mm = 20.0\ntarget_probability = 0.1\n";

    fn refusal(text: &str, reader: Reader) -> String {
        check(&parse(text, "f").unwrap(), reader)
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn each_command_refuses_the_sections_of_the_other() {
        let e = refusal(&format!("{BASE}{OPTIMIZE}"), Reader::Sweep);
        assert!(e.starts_with("invalid optimize = "), "{e}");
        assert!(e.contains("auger optimize-spacing FILE"), "{e}");
        let stopping = "[stopping]\nmean_relative_se = 0.1\nmax_instances = 8\n";
        let e = refusal(
            &format!("{BASE}{OPTIMIZE}{STUDY}{stopping}"),
            Reader::OptimizeSpacing,
        );
        assert!(e.starts_with("invalid stopping = "), "{e}");
        check(&parse(BASE, "f").unwrap(), Reader::Sweep).unwrap();
        check(
            &parse(&format!("{BASE}{OPTIMIZE}{STUDY}"), "f").unwrap(),
            Reader::OptimizeSpacing,
        )
        .unwrap();
    }

    #[test]
    fn optimize_spacing_needs_the_limit_it_decides_on() {
        let e = refusal(&format!("{BASE}{OPTIMIZE}"), Reader::OptimizeSpacing);
        assert!(e.starts_with("invalid spacing_study = missing"), "{e}");
    }
}
