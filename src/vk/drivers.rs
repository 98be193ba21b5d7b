//! The second driver and the current validation layer that `bash .ci/install-deps` unpacks from
//! Debian's chromium-common into the project's own folder: SwiftShader, so every run can hold
//! its verdicts against an independently written Vulkan implementation beside lavapipe, and
//! Chromium's build of the Khronos validation layer, two years newer than Debian 12's.
//!
//! Neither is installed system-wide, so the loader must be told where they are: SwiftShader
//! through `VK_ADD_DRIVER_FILES` (it then enumerates beside the system's drivers and is picked
//! only by `--device SwiftShader`, `vk::device`), the layer through `VK_LAYER_PATH`. Both are
//! set in this process before the loader starts and are inherited by every worker.

use std::path::PathBuf;

use anyhow::{bail, Result};

/// The environment variable that moves the project's driver folder.
pub const DRIVERS_ENV: &str = "REFLECTBUMP_DRIVERS";

/// What a user types to get SwiftShader and the current layer.
pub const INSTALL_HINT: &str = "run `bash .ci/install-deps`: it unpacks SwiftShader and the \
                                current validation layer from Debian's chromium-common into \
                                ~/.local/share/reflectbump/drivers (or $REFLECTBUMP_DRIVERS)";

/// Where `.ci/install-deps` puts them: `$REFLECTBUMP_DRIVERS`, else
/// `$XDG_DATA_HOME/reflectbump/drivers`, else `~/.local/share/reflectbump/drivers`.
pub fn drivers_dir() -> Option<PathBuf> {
    let non_empty = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty());
    if let Some(d) = non_empty(DRIVERS_ENV) {
        return Some(PathBuf::from(d));
    }
    // `home_dir` reads $HOME, else the user's passwd entry, as `.ci/install-deps` does.
    let data = non_empty("XDG_DATA_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::home_dir().map(|h| h.join(".local/share")))?;
    Some(data.join("reflectbump/drivers"))
}

/// SwiftShader's ICD manifest, where its library is there too.
pub fn swiftshader_manifest() -> Option<PathBuf> {
    let dir = drivers_dir()?.join("swiftshader");
    let manifest = dir.join("vk_swiftshader_icd.json");
    (manifest.is_file() && dir.join("libvk_swiftshader.so").is_file()).then_some(manifest)
}

/// The version of chromium-common SwiftShader came from (its VERSION file), for reports.
pub fn swiftshader_version() -> Option<String> {
    let file = drivers_dir()?.join("swiftshader/VERSION");
    std::fs::read_to_string(file)
        .ok()
        .map(|v| v.trim().to_string())
}

/// The folder holding the current validation layer and its manifest.
pub fn current_layer_dir() -> Option<PathBuf> {
    let dir = drivers_dir()?.join("validation-layer");
    let complete = dir.join("VkLayer_khronos_validation.json").is_file()
        && dir.join("libVkLayer_khronos_validation.so").is_file();
    complete.then_some(dir)
}

/// Lets the loader see the project's SwiftShader beside the system's drivers, unless the user
/// chose the drivers themselves (`VK_ICD_FILENAMES` or `VK_DRIVER_FILES`, which the loader
/// takes as the whole list). Call before any Vulkan call and before any thread starts.
pub fn register_swiftshader() {
    let chosen = ["VK_ICD_FILENAMES", "VK_DRIVER_FILES"]
        .iter()
        .any(|k| std::env::var_os(k).is_some_and(|v| !v.is_empty()));
    let Some(manifest) = swiftshader_manifest().filter(|_| !chosen) else {
        return;
    };
    let mut files = std::env::var_os("VK_ADD_DRIVER_FILES").unwrap_or_default();
    if files
        .to_string_lossy()
        .split(':')
        .any(|f| manifest.as_os_str() == f)
    {
        return;
    }
    if !files.is_empty() {
        files.push(":");
    }
    files.push(&manifest);
    // Single-threaded here (main's first step); the loader reads it when it starts.
    std::env::set_var("VK_ADD_DRIVER_FILES", files);
}

/// Points the loader at the validation layer `choice` names: `current` (the one
/// `.ci/install-deps` unpacks), `system` (the installed package's), or a folder holding a
/// layer manifest. Call before any Vulkan call and before any thread starts.
pub fn select_validation_layer(choice: &str) -> Result<()> {
    let dir = match choice {
        "system" => return Ok(()),
        "current" => match current_layer_dir() {
            Some(d) => d,
            None => bail!("--validation-layer current: the current validation layer is not installed; {INSTALL_HINT}"),
        },
        path => {
            let dir = PathBuf::from(path);
            if !dir.join("VkLayer_khronos_validation.json").is_file() {
                bail!(
                    "--validation-layer {path}: no VkLayer_khronos_validation.json in that \
                     folder (give `current`, `system`, or a folder holding the layer's manifest)"
                );
            }
            dir
        }
    };
    // VK_LAYER_PATH replaces the loader's search for explicit layers, so this layer is the one
    // `--validation` enables. Single-threaded here, as above.
    std::env::set_var("VK_LAYER_PATH", dir);
    Ok(())
}

/// Why `wanted` found no device, where it names SwiftShader and SwiftShader is not installed
/// or the loader could not open it.
pub fn missing_swiftshader_hint(wanted: &str) -> Option<String> {
    if !wanted.to_lowercase().contains("swiftshader") {
        return None;
    }
    Some(match swiftshader_manifest() {
        None => format!("SwiftShader is not installed: {INSTALL_HINT}"),
        Some(m) => format!(
            "SwiftShader's manifest {} is there but the loader did not open it (a broken \
             unpack, or VK_ICD_FILENAMES / VK_DRIVER_FILES set): remove {} and run \
             `bash .ci/install-deps` again, or unset those variables",
            m.display(),
            m.parent()
                .map(|p| p.display().to_string())
                .unwrap_or_default()
        ),
    })
}
