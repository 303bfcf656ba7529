//! The output folder: where a run may write. Outputs never go into input folders; paths are
//! compared after resolving `.`, `..` and symbolic links.
use crate::error::RunError;
use crate::scene::Plan;
use std::path::{Path, PathBuf};

/// An absolute path with `.` and `..` resolved, following symbolic links of the part that
/// exists (so two spellings of one folder compare equal even before it is created).
pub(crate) fn normalize(p: &Path) -> PathBuf {
    let abs = if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_default().join(p)
    };
    let mut out = PathBuf::new();
    for c in abs.components() {
        match c {
            std::path::Component::ParentDir => {
                out.pop();
            }
            std::path::Component::CurDir => {}
            other => out.push(other),
        }
    }
    // Resolve links on the longest existing ancestor.
    let mut head = out.clone();
    let mut tail = Vec::new();
    while !head.exists() {
        match head.file_name() {
            Some(n) => tail.push(n.to_os_string()),
            None => break,
        }
        head.pop();
    }
    let mut res = std::fs::canonicalize(&head).unwrap_or(head);
    for n in tail.into_iter().rev() {
        res.push(n);
    }
    res
}

/// Outputs never go into input folders: the output folder must not be the input folder (the
/// OpenFOAM case, or the folder of the `.smv` or VTK file) or lie inside it. Creates it.
pub(crate) fn check_out_dir(plan: &Plan, final_dir: &Path) -> Result<(), RunError> {
    let input_root = if plan.data_path.is_dir() {
        plan.data_path.clone()
    } else {
        plan.data_path.parent().map(Path::to_path_buf).unwrap_or_default()
    };
    let (out, input) = (normalize(final_dir), normalize(&input_root));
    if out.starts_with(&input) {
        return Err(RunError::Output {
            path: final_dir.to_path_buf(),
            message: format!(
                "is inside the input folder {}; choose an output.dir outside it",
                input.display()
            ),
        });
    }
    std::fs::create_dir_all(&plan.out_dir).map_err(|e| RunError::Output {
        path: plan.out_dir.clone(),
        message: e.to_string(),
    })
}
