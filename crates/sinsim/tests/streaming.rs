//! The streaming pipeline against the same stages composed as batches: every stage run over the whole
//! run's samples stored in memory, one stage after the other. The two must agree bit for bit, so that
//! streaming is an implementation choice and never changes a result.

use sinsim::imu::ErrorInjector;
use sinsim::nav::{Strapdown, Vertical};
use sinsim::records::{ImuIncrement, Sample};
use sinsim::scenario::Scenario;
use sinsim::sim::Simulation;
use sinsim::trajectory::TruthGenerator;

fn batch_equals_stream(text: &str, name: &str) {
    let s = Scenario::from_toml_str(text, name).unwrap();
    let plan = s.plan().unwrap();
    let rate = s.imu.rate_hz;

    // Batch: truth for the whole run, then the errors over all of it, then navigation over all of it.
    let truth: Vec<Sample> = TruthGenerator::new(&plan, rate)
        .collect::<Result<_, _>>()
        .unwrap();
    let mut injector = ErrorInjector::new(&s.imu.errors, s.seed);
    let measured: Vec<ImuIncrement> = truth.iter().map(|t| injector.apply(&t.imu)).collect();
    let t0 = TruthGenerator::new(&plan, rate).initial();
    let mut nav = Strapdown::new(s.nav.initial_error.apply(&t0), s.nav.config);
    let n_sub = s.nav.config.subsamples;
    let mut batch_nav = Vec::new();
    for (chunk, t) in measured.chunks_exact(n_sub).zip(truth.chunks_exact(n_sub)) {
        nav.update(chunk);
        if let Vertical::Damped { time_constant_s } = s.nav.vertical {
            let dt: f64 = chunk.iter().map(|m| m.dt).sum();
            nav.damp_vertical(t[n_sub - 1].truth.height, dt, time_constant_s);
        }
        batch_nav.push(*nav.state());
    }

    // Stream.
    let mut k_sample = 0;
    let mut k_update = 0;
    for step in Simulation::new(&s).rate_hz(rate).run().unwrap() {
        let step = step.unwrap();
        let b = &truth[k_sample];
        assert_eq!(
            step.sample.truth, b.truth,
            "{name}: truth at sample {k_sample}"
        );
        assert_eq!(
            step.sample.imu, b.imu,
            "{name}: ideal IMU at sample {k_sample}"
        );
        assert_eq!(
            step.measured, measured[k_sample],
            "{name}: measured IMU at sample {k_sample}"
        );
        k_sample += 1;
        if let Some(u) = step.update {
            assert_eq!(
                u.nav, batch_nav[k_update],
                "{name}: navigation at update {k_update}"
            );
            k_update += 1;
        }
    }
    assert_eq!(k_sample, truth.len());
    assert_eq!(k_update, batch_nav.len());
    assert!(k_update > 1000, "{name}: {k_update} updates");
}

/// The paper's flight with its Table 1 errors (white noise and biases, 2 sub-samples).
#[test]
fn paper_scenario_streams_as_it_batches() {
    batch_equals_stream(include_str!("../../../examples/paper.toml"), "paper.toml");
}

/// The one-hour ship with the tactical preset (turn-on biases, bias instability, random walks), a
/// quantizer, initial errors, 3 sub-samples and the damped vertical channel.
#[test]
fn ship_scenario_streams_as_it_batches() {
    let text = include_str!("../../../examples/ship.toml").replace(
        "[imu]\nrate_hz = 50.0\n",
        "[imu]\nrate_hz = 50.0\npreset = \"tactical\"\n[imu.gyro]\nlsb_arcsec = 0.5\n\
         [nav]\nsubsamples = 3\nvertical = \"damped\"\n\
         [nav.initial_error]\nattitude_arcsec = [10, -5, 60]\nvelocity_mps = [0.01, 0, 0]\n",
    );
    assert!(text.contains("vertical = \"damped\""));
    batch_equals_stream(&text, "ship.toml");
}
