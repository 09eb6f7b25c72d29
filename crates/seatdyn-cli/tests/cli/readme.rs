//! What the README promises a newcomer: the repository stands alone, its commands run,
//! and Ctrl-C stops long work.

use super::*;

/// Issue 29: the README sent readers, and `bench/run.sh` its runs, to `../shared`, which
/// a user's clone does not have. No file a user reads or runs may point outside the
/// repository (`.ci/run` also runs `bench/run.sh --quick` in a fresh clone).
#[test]
fn the_repository_stands_alone() {
    // (.ci/run names ../shared only to check that the fresh clone has none beside it.)
    let mut files = vec![repo().join("README.md"), repo().join("BENCHMARKS.md")];
    for dir in ["bench", "examples", "models", "studies", "tests"] {
        let mut stack = vec![repo().join(dir)];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().path()) {
                if e.is_dir() {
                    stack.push(e);
                } else if e.extension().is_some_and(|x| ["md", "sh", "py", "toml"].contains(&x.to_str().unwrap())) {
                    files.push(e);
                }
            }
        }
    }
    assert!(files.len() > 20, "{} files", files.len());
    let outside: Vec<String> = files
        .iter()
        .filter(|f| std::fs::read_to_string(f).unwrap_or_default().contains(&["..", "/shared"].concat()))
        .map(|f| f.display().to_string())
        .collect();
    assert!(outside.is_empty(), "files that point outside the repository: {outside:?}");
}

/// Issue 29: Ctrl-C stops long work at its next integration step: exit 130, the old
/// result folder left as it was, no staging folder left behind. (A run that ignored
/// SIGINT would run its 1e7 forcing periods, about a quarter of an hour, to the end.)
#[test]
fn sigint_stops_long_work_with_exit_130() {
    let dir = tmpdir("sigint");
    let m = repo().join("models/pilot-cushion-5dof.toml");
    let cases: [&[&str]; 3] = [
        &["lyapunov", "--periods", "10000000"],
        &["poincare", "--channel", "m1", "--points", "1000000"],
        &["simulate", "--duration", "3000", "--fs", "10"],
    ];
    for args in cases {
        let out = dir.join(args[0]);
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("old.txt"), "kept").unwrap();
        let mut child = exe()
            .arg(args[0])
            .arg(&m)
            .args(&args[1..])
            .arg("--out")
            .arg(&out)
            .stderr(std::process::Stdio::piped())
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(1500));
        assert!(child.try_wait().unwrap().is_none(), "{args:?} ended before the signal");
        sigint(child.id());
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(130), "{args:?}: {err}");
        assert!(err.contains("interrupted"), "{args:?}: {err}");
        let left: Vec<String> =
            std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into()).collect();
        assert_eq!(left, vec!["old.txt".to_string()], "{args:?}: the old folder changed");
        let staging = std::fs::read_dir(&dir)
            .unwrap()
            .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().starts_with('.'))
            .count();
        assert_eq!(staging, 0, "{args:?}: a staging folder was left");
    }
}

/// The README's first command is `cargo run --release -- simulate MODEL ...` from the
/// repository root. Cargo can only pick the binary if the workspace's default members
/// hold exactly one (reference: cargo's rule for `cargo run` without `--bin`), so this
/// checks that they do and that it is seatdyn; then runs the command's arguments on the
/// binary and finds the files the README promises.
#[test]
fn the_readme_main_command_runs() {
    let manifest = std::fs::read_to_string(repo().join("Cargo.toml")).unwrap();
    let line = manifest.lines().find(|l| l.starts_with("default-members")).expect("default-members");
    let list = &line[line.find('[').unwrap() + 1..line.find(']').unwrap()];
    let mut with_binaries = vec![];
    for member in list.split(',').map(|m| m.trim().trim_matches('"')) {
        let dirs: Vec<PathBuf> = match member.strip_suffix("/*") {
            Some(parent) => std::fs::read_dir(repo().join(parent)).unwrap().map(|e| e.unwrap().path()).collect(),
            None => vec![repo().join(member)],
        };
        for d in dirs {
            if d.join("src/main.rs").is_file() || d.join("src/bin").is_dir() {
                with_binaries.push(d.file_name().unwrap().to_string_lossy().into_owned());
            }
        }
    }
    assert_eq!(with_binaries, ["seatdyn-cli"], "default members with binaries: {with_binaries:?}");
    let readme = std::fs::read_to_string(repo().join("README.md")).unwrap();
    let block = readme.split("```sh\n").nth(1).unwrap();
    let command = block.lines().next().unwrap();
    let args: Vec<&str> =
        command.strip_prefix("cargo run --release -- ").expect("the first command is cargo run").split(' ').collect();
    let dir = tmpdir("readme");
    let mut cmd = exe();
    for a in &args {
        cmd.arg(if a.starts_with("out/") { dir.join(a).into_os_string() } else { a.into() });
    }
    let out = cmd.current_dir(repo()).output().unwrap();
    assert!(out.status.success(), "{command}: {}", String::from_utf8_lossy(&out.stderr));
    for f in ["timeseries.csv", "summary.json", "report.html"] {
        assert!(dir.join("out/suspension-seat").join(f).is_file(), "{f}");
    }
}

/// The README's identification example runs as written (reference: the generating
/// k = 14 000 N/m and c = 450 N s/m of its record), and so do its validate and
/// `simulate --params` lines.
#[test]
fn the_readme_identification_example_runs() {
    let dir = tmpdir("readme-identify");
    let readme = std::fs::read_to_string(repo().join("README.md")).unwrap();
    let lines: Vec<&str> =
        readme.lines().filter(|l| l.starts_with("seatdyn ") && l.contains("examples/identify/")).collect();
    assert_eq!(lines.len(), 3, "{lines:?}");
    for line in lines {
        let args: Vec<&str> = line.split('#').next().unwrap().split_whitespace().skip(1).collect();
        let args: Vec<String> = args
            .iter()
            .map(|a| if a.starts_with("examples/") { repo().join(a).display().to_string() } else { a.to_string() })
            .collect();
        let out = exe().args(&args).current_dir(&dir).output().unwrap();
        assert!(out.status.success(), "{line}: {}", String::from_utf8_lossy(&out.stderr));
    }
    let x = result_values(&dir.join("out/fit"));
    assert!((x[0] / 14000.0 - 1.0).abs() < 1e-4 && (x[1] / 450.0 - 1.0).abs() < 1e-4, "{x:?}");
    let v = read_json(dir.join("out/val/validation.json"));
    assert!(v["records"][0]["time_max_abs_deviation"].as_f64().unwrap() < 1e-3, "{v}");
    assert!(dir.join("out/fitted/timeseries.csv").is_file());
}
