//! The benchmark's report has every figure, finite and positive. No speed threshold: speed
//! lives in `reflectbump bench`.

#[test]
fn quick_bench_writes_a_complete_report() {
    let dir = crate::common::tempdir("bench");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_reflectbump"))
        .args(["--validation", "bench", "--quick"])
        .arg(format!("--out={}", dir.display()))
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(0));
    // Every row has as many cells as the header has columns (none holds a space).
    let table = std::fs::read_to_string(dir.join("table.txt")).unwrap();
    let mut lines = table.lines().take_while(|l| !l.starts_with("time ~"));
    let header = lines.next().unwrap().split_whitespace().count();
    assert_eq!(header, reflectbump::bench::TABLE_COLUMNS.len());
    for row in lines {
        assert_eq!(row.split_whitespace().count(), header, "{row}");
    }
    for f in [
        "table.txt",
        "bench.json",
        "frames.csv",
        "speed-vs-error.png",
        "speed-vs-error.svg",
        "setup-vs-vertices.png",
        "setup-vs-vertices.svg",
    ] {
        assert!(
            std::fs::metadata(dir.join(f))
                .map(|m| m.len() > 0)
                .unwrap_or(false),
            "{f} missing"
        );
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("bench.json")).unwrap()).unwrap();
    let positive = |v: &serde_json::Value, what: &str| {
        let x = v
            .as_f64()
            .unwrap_or_else(|| panic!("{what} is not a number: {v}"));
        assert!(x.is_finite() && x > 0.0, "{what} = {x}");
    };
    for key in [
        "name",
        "driver_info",
        "api_version",
        "timestamp_period_ns",
        "timestamp_valid_bits",
    ] {
        assert!(!json["device"][key].is_null(), "device.{key}");
    }
    let variants = json["variants"].as_array().unwrap();
    assert!(variants.len() >= 12);
    for v in variants {
        let name = v["name"].as_str().unwrap();
        for key in ["median", "p5", "p95", "min", "mean"] {
            positive(&v["gpu_ms"][key], &format!("{name}.gpu_ms.{key}"));
            positive(&v["cpu_ms"][key], &format!("{name}.cpu_ms.{key}"));
        }
        assert!(v["gpu_ms"]["stddev"].as_f64().unwrap().is_finite());
        for key in ["mpix_per_s", "ratio_to_fill", "ratio_to_fetch"] {
            positive(&v[key], &format!("{name}.{key}"));
        }
        assert!(v["spirv_instructions"].as_u64().unwrap() > 0, "{name}");
        if v["group"] == "floor" || v["group"] == "cost" {
            // Not correct programs: no error is claimed for them.
            assert!(v["angle_max"].is_null(), "{name} has an error");
        } else {
            positive(&v["angle_max"], &format!("{name}.angle_max"));
            // A heavy tail can put the mean above the 99th percentile (NEAREST's few
            // face-crossing pixels do); neither exceeds the maximum.
            let max = f(&v["angle_max"]);
            assert!(
                f(&v["angle_p99"]) <= max && f(&v["angle_mean"]) <= max,
                "{name}: {v}"
            );
        }
    }
    error_bounds(variants);
    scale_exponents(&json);
    reflect_profile(&json);
    let get = |name: &str| variants.iter().find(|v| v["name"] == name).unwrap();
    // The paper's point, as the bench measures it: the reflective program follows the bumps,
    // the approximations do not (measured p99: 1.6e-3 rad against 1.1 to 2.1 rad).
    for approx in ["per-vertex", "embm.constant", "embm.per-vertex-2x2"] {
        assert!(
            f(&get(approx)["angle_p99"]) > 100.0 * f(&get("reflect")["angle_p99"]),
            "{approx} is not less accurate than reflect"
        );
    }
    for key in [
        "one_thread_mpix_per_s",
        "all_threads_mpix_per_s",
        "device_mpix_per_s",
        "all_threads_over_device",
    ] {
        positive(&json["cpu_model"][key], key);
    }
    // The vertex sweep: --quick's two torus and two patch sizes, each with both set-ups.
    let sweep = json["vertex_sweep"].as_array().unwrap();
    assert_eq!(sweep.len(), 8);
    for p in sweep {
        positive(&p["gpu_ms"], "vertex_sweep.gpu_ms");
        positive(&p["vertices"], "vertex_sweep.vertices");
    }
    host_setup_costs(sweep);
    for setup in ["cpu", "gpu"] {
        assert_eq!(sweep.iter().filter(|p| p["setup"] == setup).count(), 4);
    }
    let bounds = json["vertex_bound"].as_array().unwrap();
    assert_eq!(bounds.len(), 4);
    for b in bounds {
        positive(&b["plateau_ms"], "vertex_bound.plateau_ms");
    }
    let csv = std::fs::read_to_string(dir.join("frames.csv")).unwrap();
    assert!(csv.lines().count() > variants.len() * 2);
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// The reflective variants' errors against the exact bumpy reflection (angle) and against
/// their own f64 model (colour), on --quick's 256 x 256 torus on lavapipe. Measured there:
/// angle p99 1.6e-3 to 1.9e-3 rad for HILO16 (every formulation, cube size and filter),
/// 9.9e-3 HILO8, 8.9e-3 RGBA16F, 2.2e-2 RGB8; mean colour error 0.04 to 1.19 steps, 6.0 for
/// RGB8. The bounds are those figures with a margin of about 2.5x for another llvmpipe
/// configuration; a bench whose truth is wrong errs by about 1 rad.
fn error_bounds(variants: &[serde_json::Value]) {
    for v in variants
        .iter()
        .filter(|v| v["name"].as_str().unwrap().starts_with("reflect"))
    {
        let name = v["name"].as_str().unwrap();
        let (angle, colour) = match name {
            "reflect.rgb8" => (0.05, 15.0),
            "reflect.hilo8" | "reflect.rgba16f" => (0.025, 3.0),
            _ => (5e-3, 3.0),
        };
        let (p99, mean) = (f(&v["angle_p99"]), f(&v["colour_mean"]));
        assert!(p99 <= angle, "{name}: angle p99 {p99} rad > {angle}");
        assert!(
            mean <= colour,
            "{name}: mean colour error {mean} > {colour}"
        );
    }
}

/// Each exponent is the least-squares slope of log time on log pixels over the points the
/// report lists; --quick's two sizes sit in the frame's fixed cost, so beyond that only a
/// range is asserted: time neither falls as fast as 1/pixels nor grows faster than pixels^2
/// (measured -0.21 to 0.71).
fn scale_exponents(json: &serde_json::Value) {
    let points = json["scale"].as_array().unwrap();
    for e in json["scale_exponents"].as_array().unwrap() {
        let (name, k) = (e[0].as_str().unwrap(), f(&e[1]));
        let fit: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p["variant"] == name)
            .map(|p| (f(&p["pixels"]).ln(), f(&p["gpu_ms"]).ln()))
            .collect();
        assert!(fit.len() >= 2, "{name}: {} sizes", fit.len());
        let slope = reflectbump::bench::fit_slope(&fit);
        assert!(
            (k - slope).abs() < 1e-9,
            "{name}: exponent {k}, fit {slope}"
        );
        assert!(k > -1.0 && k < 2.0, "exponent of {name} = {k}");
    }
}

/// The host's set-up cost grows with the mesh on the CPU set-up (measured 10x to 12x for 15x
/// the vertices) and is near nothing with the GPU set-up (measured 25x to 600x less).
fn host_setup_costs(sweep: &[serde_json::Value]) {
    let host = |mesh: &str, setup: &str| -> Vec<(f64, f64)> {
        let mut v: Vec<(f64, f64)> = sweep
            .iter()
            .filter(|p| p["mesh"] == mesh && p["setup"] == setup)
            .map(|p| (f(&p["vertices"]), f(&p["cpu_setup_ms"])))
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    };
    for mesh in ["torus", "patch"] {
        let (cpu, gpu) = (host(mesh, "cpu"), host(mesh, "gpu"));
        assert!(cpu.windows(2).all(|w| w[1].1 > w[0].1), "{mesh}: {cpu:?}");
        for (c, g) in cpu.iter().zip(&gpu) {
            assert!(g.1 < c.1, "{mesh}: GPU set-up host cost {g:?} >= CPU {c:?}");
        }
    }
}

#[test]
fn pareto_front_keeps_the_undominated_points() {
    use reflectbump::bench::plot::pareto_front;
    let pts = [(1.0, 1.0), (2.0, 0.5), (1.5, 2.0), (3.0, 0.1), (2.5, 0.6)];
    assert_eq!(pareto_front(&pts), vec![0, 1, 3]);
    assert!(
        (reflectbump::bench::fit_slope(&[(0.0, 1.0), (1.0, 3.0), (2.0, 5.0)]) - 2.0).abs() < 1e-12
    );
}

/// reflect's profile has the floors' two parts, the three cost passes' and the rest, and they
/// add up to its time over floor.fetch (the rest is defined as what they leave).
fn reflect_profile(json: &serde_json::Value) {
    let profiles = json["profiles"].as_array().unwrap();
    let reflect = profiles.iter().find(|p| p["variant"] == "reflect").unwrap();
    let parts = reflect["parts"].as_array().unwrap();
    assert_eq!(parts.len(), 6, "{reflect}");
    let sum: f64 = parts.iter().map(|p| f(&p["share"]["ratio"])).sum();
    let total = f(&reflect["total"]["ratio"]);
    assert!((sum - total).abs() < 1e-9 * total, "{sum} against {total}");
    for p in parts {
        assert!(f(&p["share"]["lo"]) <= f(&p["share"]["hi"]), "{p}");
    }
}
