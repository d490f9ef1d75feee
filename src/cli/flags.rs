//! The library's settings by the CLI's flags: an error of the library
//! names a setting as the library calls it (`sample_distance`,
//! `azimuth/elevation/zoom`); the CLI says which of its flags sets it
//! (`--sample-distance`), where the command run has one.

use clap::Command;

/// The settings whose flag is not their name with `-` for `_`.
const RENAMED: [(&str, &str); 2] = [
    // `GridInput::raw_type` is `--type` of `--raw`.
    ("raw_type", "type"),
    // The recording a replay serves from is made for `render --replay`.
    ("recording", "replay"),
];

/// The flag of `command` (a subcommand's) that sets the library setting
/// `setting` (each part of `a/b/c` named alone), or `None` when none does.
pub fn flag_of(command: &Command, setting: &str) -> Option<String> {
    let mut any = false;
    let parts: Vec<String> = setting
        .split('/')
        .map(|part| {
            let long = RENAMED
                .iter()
                .find(|(s, _)| *s == part)
                .map_or_else(|| part.replace('_', "-"), |(_, f)| f.to_string());
            if command.get_arguments().any(|a| a.get_long() == Some(&long)) {
                any = true;
                format!("--{long}")
            } else {
                part.to_string()
            }
        })
        .collect();
    any.then(|| parts.join("/"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Arg;

    #[test]
    fn settings_become_the_flags_the_command_has() {
        let render = Command::new("render")
            .arg(Arg::new("sample_distance").long("sample-distance"))
            .arg(Arg::new("raw_type").long("type"))
            .arg(Arg::new("replay").long("replay"))
            .arg(Arg::new("azimuth").long("azimuth"))
            .arg(Arg::new("zoom").long("zoom"));
        assert_eq!(
            flag_of(&render, "sample_distance").as_deref(),
            Some("--sample-distance")
        );
        assert_eq!(flag_of(&render, "raw_type").as_deref(), Some("--type"));
        assert_eq!(flag_of(&render, "recording").as_deref(), Some("--replay"));
        assert_eq!(
            flag_of(&render, "azimuth/elevation/zoom").as_deref(),
            Some("--azimuth/elevation/--zoom")
        );
        // A setting the command has no flag for keeps its library name.
        assert_eq!(flag_of(&render, "threads"), None);
    }
}
