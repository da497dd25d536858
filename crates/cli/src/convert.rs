//! `aeroarm convert PLANAR.toml --to-3d`: the 3-D scenario that has the planar motion inside it
//! (`aeroarm_sim::spatial::convert`).

use crate::error::CliError;
use crate::output;
use aeroarm_sim::spatial::Scenario3;
use std::path::Path;

/// Why a multirotor scenario is not converted (docs/multirotor.md, "convert").
pub const MULTIROTOR_REFUSAL: &str = "a multirotor scenario (`[plant] model = \"multirotor\"`) has no 3-D \
     counterpart to convert to: `aeroarm convert --to-3d` embeds a planar run in the 3-D ducted fan, whose arm is \
     three prismatic joints driven by forces and whose base is driven by one thrust and two flaps; a multirotor's arm \
     is the URDF's tree of revolute joints and its base is driven by its rotors, which that model cannot represent \
     (it is already a 3-D scenario: run it as it is)";

/// `aeroarm convert PLANAR.toml --to-3d [--out FILE] [--force]`: the 3-D scenario on stdout or
/// in FILE (written atomically; an existing FILE only with `--force`).
pub fn cmd_convert(path: &Path, out: Option<&Path>, force: bool) -> Result<(), CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::Input(format!("cannot read scenario {}: {e}", path.display())))?;
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    if aeroarm_sim::scenario::Family::of_text(&text).ok() == Some(aeroarm_sim::scenario::Family::Multirotor) {
        return Err(CliError::Input(format!("{}: {MULTIROTOR_REFUSAL}", path.display())));
    }
    let converted = aeroarm_sim::spatial::convert::planar_to_3d(&text, &path.display().to_string(), &stem).map_err(
        |e| match &e {
            aeroarm_sim::spatial::convert::ConvertError::Scenario(_) => {
                match crate::kind::campaign_not_scenario(path) {
                    Some(m) => CliError::Input(m),
                    None => CliError::Input(e.to_string()),
                }
            }
            _ => CliError::Input(e.to_string()),
        },
    )?;
    // what is written must load: a converter bug is never a file that looks fine
    if let Err(e) = Scenario3::parse(&converted, "the converted scenario", &stem) {
        return Err(CliError::Io(format!(
            "internal error: the converted scenario of {} does not load: {e}",
            path.display()
        )));
    }
    match out {
        None => {
            print!("{converted}");
            Ok(())
        }
        Some(file) => {
            if file.is_dir() {
                return Err(CliError::Input(format!("--out {}: is a directory, not a file", file.display())));
            }
            if file.exists() && !force {
                return Err(CliError::Input(format!(
                    "--out {}: the file exists; use --force to replace it",
                    file.display()
                )));
            }
            output::write_atomic(file, converted.as_bytes())
                .map_err(|e| CliError::Io(format!("cannot write {}: {e}", file.display())))?;
            eprintln!("{} -> {} (3-D)", path.display(), file.display());
            Ok(())
        }
    }
}
