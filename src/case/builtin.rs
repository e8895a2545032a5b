//! Built-in cases, embedded in the binary (the TOML files beside this one).

/// Name and TOML text of every built-in case.
pub const BUILTIN: &[(&str, &str)] = &[
    ("plate-steady", include_str!("builtin/plate-steady.toml")),
    ("wagner", include_str!("builtin/wagner.toml")),
    ("pitch-heave", include_str!("builtin/pitch-heave.toml")),
    ("heave-garrick", include_str!("builtin/heave-garrick.toml")),
    ("lunate-small", include_str!("builtin/lunate-small.toml")),
    ("chopra-large", include_str!("builtin/chopra-large.toml")),
    ("waving-small", include_str!("builtin/waving-small.toml")),
    (
        "anguilliform-recoil",
        include_str!("builtin/anguilliform-recoil.toml"),
    ),
    ("saithe-2d", include_str!("builtin/saithe-2d.toml")),
    (
        "oscillating-bl",
        include_str!("builtin/oscillating-bl.toml"),
    ),
    ("eel", include_str!("builtin/eel.toml")),
    ("eel-recoil", include_str!("builtin/eel-recoil.toml")),
    ("beam-small", include_str!("builtin/beam-small.toml")),
    ("eel-beam", include_str!("builtin/eel-beam.toml")),
    ("eel-ebt", include_str!("builtin/eel-ebt.toml")),
    ("eel-free", include_str!("builtin/eel-free.toml")),
    ("saithe-free", include_str!("builtin/saithe-free.toml")),
    (
        "plate3d-steady",
        include_str!("builtin/plate3d-steady.toml"),
    ),
    ("impulsive3d", include_str!("builtin/impulsive3d.toml")),
    ("heave-ar8", include_str!("builtin/heave-ar8.toml")),
    ("waving3d-ar02", include_str!("builtin/waving3d-ar02.toml")),
    (
        "swimmer3d-large",
        include_str!("builtin/swimmer3d-large.toml"),
    ),
    ("waving3d-ar20", include_str!("builtin/waving3d-ar20.toml")),
    (
        "swimmer3d-tapered",
        include_str!("builtin/swimmer3d-tapered.toml"),
    ),
];

/// The TOML text of the built-in case `name`.
pub fn builtin(name: &str) -> Option<&'static str> {
    BUILTIN.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}
