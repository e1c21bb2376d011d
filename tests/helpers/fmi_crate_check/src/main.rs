//! fmi-crate-check PATH...: each PATH (a modelDescription.xml, or an .fmu that the crate
//! imports: unzips and parses) read by the Rust `fmi` crate 0.8.0.  One line per path,
//! "ok PATH" or "refused PATH: ERROR"; exit status 1 if any was refused.
use std::path::Path;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi3::import::Fmi3Import;
use fmi::schema::fmi2::Fmi2ModelDescription;
use fmi::schema::fmi3::Fmi3ModelDescription;
use fmi::schema::minimal::MinModelDescription;
use fmi::schema::traits::FmiModelDescription;
use fmi::schema::MajorVersion;

fn read_xml(path: &Path) -> Result<(), String> {
    let xml = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
    let version = MinModelDescription::deserialize(&xml)
        .and_then(|m| m.major_version())
        .map_err(|e| format!("{e:?}"))?;
    match version {
        MajorVersion::FMI2 => Fmi2ModelDescription::deserialize(&xml).map(|_| ()),
        MajorVersion::FMI3 => Fmi3ModelDescription::deserialize(&xml).map(|_| ()),
        MajorVersion::FMI1 => return Err("FMI 1.0".into()),
    }
    .map_err(|e| format!("{e:?}"))
}

fn import_fmu(path: &Path) -> Result<(), String> {
    let version = fmi::import::peek_descr_path(path)
        .map_err(|e| format!("{e:?}"))?
        .major_version()
        .map_err(|e| format!("{e:?}"))?;
    match version {
        MajorVersion::FMI2 => fmi::import::from_path::<Fmi2Import>(path).map(|_| ()),
        MajorVersion::FMI3 => fmi::import::from_path::<Fmi3Import>(path).map(|_| ()),
        MajorVersion::FMI1 => return Err("FMI 1.0".into()),
    }
    .map_err(|e| format!("{e:?}"))
}

fn main() {
    let mut refused = false;
    for arg in std::env::args().skip(1) {
        let path = Path::new(&arg);
        let result = if arg.ends_with(".fmu") { import_fmu(path) } else { read_xml(path) };
        match result {
            Ok(()) => println!("ok {arg}"),
            Err(e) => {
                println!("refused {arg}: {e}");
                refused = true;
            }
        }
    }
    std::process::exit(if refused { 1 } else { 0 });
}
