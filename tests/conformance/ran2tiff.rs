//! `vismatch --sequence --compat pcond` against RADIANCE's `ran2tiff` recipe, run step by step
//! with RADIANCE's own tools (pfilt, pvalue, rcalc, total, histo, rlam, pcond -I): the moving
//! histogram of every frame, and the mapping pcond makes of it.
//!
//! ran2tiff is a csh script; the script below is ours and runs the same commands with the same
//! numbers (128×128 reduction, the 10⁻⁷ cd/m² cut, ±0.01 around the sequence's range, 200
//! bins, weight 0.9). The frames are the rendered office, dimmed twice and lit again.

use crate::oracle::{render_scenes, Radiance};
use std::path::{Path, PathBuf};
use std::process::Command;

/// ran2tiff's steps for frames `f0.hdr` … in the current folder: `h<i>.dat`, the histogram
/// given to pcond for frame i, and `m<i>.txt`, pcond's mapping (`-x`) with `$PCOND_OPTS`.
const RECIPE: &str = r#"
set -euo pipefail
n=$1
for ((i = 0; i < n; i++)); do
	pfilt -1 -x 128 -y 128 -p 1 f$i.hdr | pvalue -o -h -H -b -df \
		| rcalc -if1 -e 'L=$1*179;cond=L-1e-7;$1=log10(L)' > v$i.dat
done
lmin=$(cat v*.dat | total -l | rcalc -e '$1=$1-.01')
lmax=$(cat v*.dat | total -u | rcalc -e '$1=$1+.01')
for ((i = 0; i < n; i++)); do
	histo $lmin $lmax 200 < v$i.dat > new.dat
	if ((i > 0)); then
		rlam new.dat old.dat | rcalc -e '$1=$1;$2=$2+$4*0.9' > h$i.dat
	else
		cp new.dat h$i.dat
	fi
	cp h$i.dat old.dat
	pcond $PCOND_OPTS -I -x m$i.txt f$i.hdr < h$i.dat > /dev/null
done
"#;

fn table(path: &Path) -> Vec<(f64, f64)> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .filter_map(|l| {
            let mut it = l.split_whitespace().map(|t| t.parse::<f64>().ok());
            Some((it.next()??, it.next()??))
        })
        .collect()
}

fn vismatch() -> Command {
    Command::new(env!("CARGO_BIN_EXE_vismatch"))
}

fn ok(mut c: Command) {
    let o = c.output().expect("runs");
    assert!(o.status.success(), "{c:?}: {}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn the_pcond_sequence_follows_ran2tiff() {
    let Some(tools) = Radiance::find() else {
        return;
    };
    let scenes = render_scenes(&tools);
    let pick = |name: &str| -> PathBuf {
        scenes.iter().find(|(n, _)| n == name).map(|(_, p)| p.clone()).expect(name)
    };
    let frames = [pick("office"), pick("office-dim2"), pick("office-dim4"), pick("office")];
    // pcond's options and vismatch's for the same intent (the pcond front end's table).
    let cases = [
        ("", &["--contrast", "linear", "--veil", "off", "--acuity", "off", "--color", "off"][..]),
        ("-s", &["--veil", "off", "--acuity", "off", "--color", "off"][..]),
    ];
    for (pcond_opts, vm_opts) in cases {
        let dir = tempfile::tempdir().expect("temp dir");
        let d = dir.path();
        for (i, f) in frames.iter().enumerate() {
            std::fs::copy(f, d.join(format!("f{i}.hdr"))).expect("copy frame");
        }
        let path = std::env::var("PATH").unwrap_or_default();
        let o = Command::new("bash")
            .args(["-c", RECIPE, "recipe", &frames.len().to_string()])
            .current_dir(d)
            .env("PATH", format!("{}:{path}", tools.bin.display()))
            .env("PCOND_OPTS", pcond_opts)
            .output()
            .expect("bash");
        assert!(o.status.success(), "the recipe: {}", String::from_utf8_lossy(&o.stderr));
        // vismatch's three farm steps (byte-identical to --sequence, tests/sequences.rs).
        let (m, s) = (d.join("m"), d.join("s"));
        std::fs::create_dir_all(&m).unwrap();
        std::fs::create_dir_all(&s).unwrap();
        let mut measured = Vec::new();
        for i in 0..frames.len() {
            let j = m.join(format!("f{i}.json"));
            let mut c = vismatch();
            c.arg("histogram").arg(d.join(format!("f{i}.hdr"))).arg("-o").arg(&j);
            c.args(["--compat", "pcond"]).args(vm_opts);
            ok(c);
            measured.push(j);
        }
        let mut c = vismatch();
        c.arg("smooth").args(&measured).arg("--out-dir").arg(&s);
        ok(c);
        for i in 0..frames.len() {
            let state: serde_json::Value = serde_json::from_str(
                &std::fs::read_to_string(s.join(format!("f{i}.json"))).expect("state"),
            )
            .expect("json");
            let ours: Vec<(f64, f64)> = state["histogram"]
                .as_array()
                .expect("rows")
                .iter()
                .map(|r| (r[0].as_f64().unwrap(), r[1].as_f64().unwrap()))
                .collect();
            let theirs = table(&d.join(format!("h{i}.dat")));
            assert_eq!(ours.len(), theirs.len(), "frame {i}: 200 bins each");
            let centre =
                ours.iter().zip(&theirs).map(|(a, b)| (a.0 - b.0).abs()).fold(0.0, f64::max);
            let total: f64 = theirs.iter().map(|r| r.1).sum();
            let l1: f64 = ours.iter().zip(&theirs).map(|(a, b)| (a.1 - b.1).abs()).sum::<f64>();
            eprintln!(
                "ran2tiff `{pcond_opts}` frame {i}: bin centres within {centre:.1e} log10, \
                 counts {:.2}% apart (L1 of total {total:.0})",
                100.0 * l1 / total
            );
            // Measured: 2.5e-5 (rcalc and histo print six digits of the range and the centres).
            assert!(centre < 1e-4, "frame {i}: bin centres {centre}");
            // Measured: 0.05-0.10% (a sample on a bin edge in one and not the other, through
            // those printed digits and pfilt's own arithmetic).
            assert!(l1 / total < 0.005, "frame {i}: counts {:.4} apart", l1 / total);
            let map = d.join(format!("vm{i}.txt"));
            let mut c = vismatch();
            c.arg(d.join(format!("f{i}.hdr"))).arg("-o").arg(d.join(format!("o{i}.hdr")));
            c.arg("--adaptation").arg(s.join(format!("f{i}.json"))).arg("--map").arg(&map);
            c.args(["--compat", "pcond"]).args(vm_opts);
            ok(c);
            let (ours, theirs) = (table(&map), table(&d.join(format!("m{i}.txt"))));
            assert_eq!(ours.len(), theirs.len(), "frame {i}: the same bins");
            let worst = ours
                .iter()
                .zip(&theirs)
                .map(|(a, b)| ((a.1.max(1e-9) / b.1.max(1e-9)).log10()).abs())
                .fold(0.0, f64::max);
            eprintln!(
                "ran2tiff `{pcond_opts}` frame {i}: mapping within {worst:.4} log10 of pcond -I"
            );
            // Measured: at most 0.0003 log10.
            assert!(worst < 0.002, "frame {i}: mapping {worst} log10 from pcond's");
        }
    }
}
