//! `fuji farm slurm`: a render, or an animation of one scene file per frame, as Slurm array jobs.
//!
//! Two batch scripts go into the farm folder: `render.sbatch`, an array of one task per frame and
//! piece (task `t` renders piece `t mod N` of frame `t div N` with `fuji render --tile`), and
//! `merge.sbatch`, an array of one task per frame that runs `fuji merge` once every render task
//! has succeeded (`--dependency=afterok`, and `--kill-on-invalid-dep` so that a failed render
//! cancels the merge instead of leaving it pending forever). Parts go to `parts/FRAME/`, named
//! with the cut (`tile-000003-of-8.exr`), so a folder reused for another cut keeps the parts
//! apart; logs go to `logs/`. The scripts run in the folder they were written from, so scene files and meshes are
//! found at the same relative paths on every node.
//!
//! Tasks are idempotent: a rerun skips a part that is already rendered and verifies, so an array
//! can simply be submitted again after a failure.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};
use std::process::Command;

/// One frame: its scene file and where its merged image goes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Frame {
    /// The scene file.
    pub scene: PathBuf,
    /// The merged image.
    pub output: PathBuf,
}

/// What to submit.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Plan {
    /// The frames, in order.
    pub frames: Vec<Frame>,
    /// Pieces per frame.
    pub tasks: u32,
    /// The folder for the scripts, parts and logs.
    pub dir: PathBuf,
    /// The folder the tasks run in (absolute).
    pub workdir: PathBuf,
    /// The `fuji` binary the tasks run (absolute); `$FUJI` overrides it at run time.
    pub fuji: PathBuf,
    /// Render flags passed to every task (`--spp 64`, ...).
    pub render_flags: Vec<String>,
    /// Slurm partition.
    pub partition: Option<String>,
    /// Slurm time limit per task.
    pub time: Option<String>,
    /// CPUs per render task (its worker threads).
    pub cpus_per_task: u16,
    /// Job name prefix.
    pub name: String,
}

/// The most tasks one array may hold under Slurm's default `MaxArraySize` (1001).
pub const MAX_ARRAY_TASKS: u64 = 1001;

/// Quotes `s` for the shell.
fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

fn quote_path(p: &Path) -> String {
    quote(&p.display().to_string())
}

impl Plan {
    /// The folder of frame `i`'s parts.
    pub fn parts_dir(&self, i: usize) -> PathBuf {
        self.dir.join("parts").join(format!("{i:04}"))
    }

    fn header(&self, kind: &str, array: u64) -> String {
        let mut s = String::from("#!/bin/bash\n");
        let mut opt = |o: String| {
            s.push_str("#SBATCH ");
            s.push_str(&o);
            s.push('\n');
        };
        opt(format!("--job-name={}-{kind}", self.name));
        opt(format!("--array=0-{}", array - 1));
        opt(format!("--chdir={}", self.workdir.display()));
        opt(format!(
            "--output={}",
            self.dir
                .join("logs")
                .join(format!("{kind}-%A_%a.log"))
                .display()
        ));
        opt("--ntasks=1".to_string());
        if kind == "render" {
            opt(format!("--cpus-per-task={}", self.cpus_per_task));
        }
        if let Some(p) = &self.partition {
            opt(format!("--partition={p}"));
        }
        if let Some(t) = &self.time {
            opt(format!("--time={t}"));
        }
        s.push_str("set -euo pipefail\n");
        s.push_str(&format!("FUJI=${{FUJI:-{}}}\n", quote_path(&self.fuji)));
        s
    }

    fn array_of(name: &str, items: impl Iterator<Item = String>) -> String {
        let items: Vec<String> = items.map(|i| format!("  {i}")).collect();
        format!("{name}=(\n{}\n)\n", items.join("\n"))
    }

    /// The render array's script.
    pub fn render_script(&self) -> String {
        let tasks = self.frames.len() as u64 * u64::from(self.tasks);
        let mut s = self.header("render", tasks);
        s.push_str(&Self::array_of(
            "SCENES",
            self.frames.iter().map(|f| quote_path(&f.scene)),
        ));
        s.push_str(&Self::array_of(
            "PARTS",
            (0..self.frames.len()).map(|i| quote_path(&self.parts_dir(i))),
        ));
        let flags: Vec<String> = self.render_flags.iter().map(|f| quote(f)).collect();
        s.push_str(&format!(
            "N={n}\n\
             task=${{SLURM_ARRAY_TASK_ID:?}}\n\
             frame=$((task / N))\n\
             tile=$((task % N))\n\
             exec \"$FUJI\" render \"${{SCENES[$frame]}}\" --tile \"$tile/$N\" \
             --threads \"${{SLURM_CPUS_PER_TASK:-1}}\" \
             -o \"${{PARTS[$frame]}}/tile-$(printf %06d \"$tile\")-of-$N.exr\"{flags}\n",
            n = self.tasks,
            flags = if flags.is_empty() {
                String::new()
            } else {
                format!(" {}", flags.join(" "))
            },
        ));
        s
    }

    /// The merge array's script.
    pub fn merge_script(&self) -> String {
        let mut s = self.header("merge", self.frames.len() as u64);
        s.push_str(&Self::array_of(
            "PARTS",
            (0..self.frames.len()).map(|i| quote_path(&self.parts_dir(i))),
        ));
        s.push_str(&Self::array_of(
            "OUTS",
            self.frames.iter().map(|f| quote_path(&f.output)),
        ));
        s.push_str(&Self::array_of(
            "STATS",
            (0..self.frames.len())
                .map(|i| quote_path(&self.dir.join("stats").join(format!("{i:04}.json")))),
        ));
        s.push_str(&format!(
            "frame=${{SLURM_ARRAY_TASK_ID:?}}\n\
             exec \"$FUJI\" merge \"${{PARTS[$frame]}}\"/tile-*-of-{n}.exr --tiles {n} \
             -o \"${{OUTS[$frame]}}\" --stats \"${{STATS[$frame]}}\"\n",
            n = self.tasks
        ));
        s
    }

    /// Writes both scripts and makes the folders the tasks write to; returns the scripts'
    /// paths.
    pub fn write(&self) -> Result<(PathBuf, PathBuf)> {
        let tasks = self.frames.len() as u64 * u64::from(self.tasks);
        if tasks > MAX_ARRAY_TASKS {
            return Err(Error::Argument {
                flag: "--tasks",
                message: format!(
                    "{} frames of {} tasks are {tasks} array tasks, more than Slurm's default \
                     MaxArraySize allows ({MAX_ARRAY_TASKS}): use fewer tasks or submit the frames \
                     in batches",
                    self.frames.len(),
                    self.tasks
                ),
            });
        }
        let mkdir = |d: &Path| {
            std::fs::create_dir_all(d).map_err(|source| Error::Write {
                path: d.to_path_buf(),
                source,
            })
        };
        mkdir(&self.dir.join("logs"))?;
        mkdir(&self.dir.join("stats"))?;
        for i in 0..self.frames.len() {
            mkdir(&self.parts_dir(i))?;
        }
        let render = self.dir.join("render.sbatch");
        let merge = self.dir.join("merge.sbatch");
        crate::image::write_bytes(&render, self.render_script().as_bytes())?;
        crate::image::write_bytes(&merge, self.merge_script().as_bytes())?;
        Ok((render, merge))
    }
}

/// The job ids of a submission.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Submitted {
    /// The render array.
    pub render: String,
    /// The merge array.
    pub merge: String,
}

fn sbatch(args: &[&str]) -> Result<String> {
    let out = Command::new("sbatch")
        .arg("--parsable")
        .args(args)
        .output()
        .map_err(|e| Error::Farm(format!("cannot run sbatch: {e} (is Slurm installed?)")))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(Error::Farm(format!(
            "sbatch {} failed: {}",
            args.join(" "),
            err.trim()
        )));
    }
    // `--parsable` prints `id` or `id;cluster`.
    let text = String::from_utf8_lossy(&out.stdout);
    let id = text.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() || !id.bytes().all(|b| b.is_ascii_digit()) {
        return Err(Error::Farm(format!(
            "sbatch printed `{}`, not a job id",
            text.trim()
        )));
    }
    Ok(id)
}

/// The states of every task of job `id`, as `scontrol` reports them, or `None` when Slurm no
/// longer knows the job.
fn job_states(id: &str) -> Option<Vec<String>> {
    let out = Command::new("scontrol")
        .args(["show", "job", id])
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let states: Vec<String> = text
        .split_whitespace()
        .filter_map(|w| w.strip_prefix("JobState="))
        .map(str::to_string)
        .collect();
    (!states.is_empty()).then_some(states)
}

/// Submits the scripts: the render array, then the merge array depending on it. With `wait`,
/// returns once the merge has ended, and fails unless every merge task completed and wrote its
/// image.
pub fn submit(plan: &Plan, render: &Path, merge: &Path, wait: bool) -> Result<Submitted> {
    let render_id = sbatch(&[&render.display().to_string()])?;
    let dependency = format!("--dependency=afterok:{render_id}");
    let merge_path = merge.display().to_string();
    let mut args = vec![dependency.as_str(), "--kill-on-invalid-dep=yes"];
    if wait {
        args.push("--wait");
    }
    args.push(&merge_path);
    // With --wait, sbatch's own status is not the job's when the job never ran (a cancelled
    // merge ends with 0): the states and the outputs decide below.
    let merge_id = sbatch(&args)?;
    let submitted = Submitted {
        render: render_id,
        merge: merge_id,
    };
    if wait {
        let logs = plan.dir.join("logs");
        if let Some(states) = job_states(&submitted.merge) {
            if let Some(bad) = states.iter().find(|s| s.as_str() != "COMPLETED") {
                return Err(Error::Farm(format!(
                    "the merge job {} ended {bad} (render job {}); see {}",
                    submitted.merge,
                    submitted.render,
                    logs.display()
                )));
            }
        }
        for f in &plan.frames {
            if !f.output.is_file() {
                return Err(Error::Farm(format!(
                    "the merge job {} ended without writing {}; see {}",
                    submitted.merge,
                    f.output.display(),
                    logs.display()
                )));
            }
        }
    }
    Ok(submitted)
}

/// The output of frame `index` of scene `scene` for the pattern `output`: `{frame}` becomes the
/// frame number (four digits), `{scene}` the scene file's stem.
pub fn frame_output(output: &Path, index: usize, scene: &Path) -> PathBuf {
    let stem = scene
        .file_stem()
        .map_or_else(|| "scene".into(), |s| s.to_string_lossy().into_owned());
    let text = output
        .display()
        .to_string()
        .replace("{frame}", &format!("{index:04}"))
        .replace("{scene}", &stem);
    PathBuf::from(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan() -> Plan {
        Plan {
            frames: vec![
                Frame {
                    scene: "a b.toml".into(),
                    output: "out/a.exr".into(),
                },
                Frame {
                    scene: "it's.toml".into(),
                    output: "out/b.exr".into(),
                },
            ],
            tasks: 4,
            dir: "/farm".into(),
            workdir: "/work".into(),
            fuji: "/bin/fuji".into(),
            render_flags: vec!["--spp".into(), "8".into()],
            partition: Some("gpu".into()),
            time: None,
            cpus_per_task: 2,
            name: "fuji".into(),
        }
    }

    #[test]
    fn scripts_name_every_task_and_quote_paths() {
        let p = plan();
        let render = p.render_script();
        assert!(render.contains("#SBATCH --array=0-7\n"), "{render}");
        assert!(render.contains("#SBATCH --partition=gpu\n"));
        assert!(render.contains("#SBATCH --cpus-per-task=2\n"));
        assert!(!render.contains("--time"));
        assert!(render.contains("'a b.toml'"));
        assert!(render.contains(r"'it'\''s.toml'"));
        assert!(render.contains("N=4\n"));
        assert!(render.contains(" '--spp' '8'\n"));
        let merge = p.merge_script();
        assert!(merge.contains("#SBATCH --array=0-1\n"), "{merge}");
        assert!(merge.contains("/tile-*-of-4.exr --tiles 4"), "{merge}");
        assert!(merge.contains("'out/b.exr'"));
    }

    #[test]
    fn frame_outputs_follow_the_pattern() {
        let o = frame_output(
            Path::new("out/{scene}-{frame}.exr"),
            7,
            Path::new("s/shot.toml"),
        );
        assert_eq!(o, PathBuf::from("out/shot-0007.exr"));
    }
}
