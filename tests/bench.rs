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
            assert!(v["angle_mean"].as_f64().unwrap().is_finite());
        }
    }
    for (name, k) in json["scale_exponents"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p[0].clone(), p[1].clone()))
    {
        // A fit over --quick's small frames on a shared machine: its value is a measurement
        // (CI once saw -0.06 for a variant whose time barely grows there), so only its being
        // a number is asserted.
        let k = k.as_f64().unwrap_or(f64::NAN);
        assert!(k.is_finite(), "exponent of {name} = {k}");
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
        assert!(p["cpu_setup_ms"].as_f64().unwrap() >= 0.0, "{p}");
    }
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

#[test]
fn pareto_front_keeps_the_undominated_points() {
    use reflectbump::plot::pareto_front;
    let pts = [(1.0, 1.0), (2.0, 0.5), (1.5, 2.0), (3.0, 0.1), (2.5, 0.6)];
    assert_eq!(pareto_front(&pts), vec![0, 1, 3]);
    assert!(
        (reflectbump::bench::fit_slope(&[(0.0, 1.0), (1.0, 3.0), (2.0, 5.0)]) - 2.0).abs() < 1e-12
    );
}
