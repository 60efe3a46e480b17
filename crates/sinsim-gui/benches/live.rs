//! Live mode's cost per frame over a two-hour flight: the worker extends the running pipeline by the
//! frame's own samples, so the time per frame stays the same from the first minute to the last.
//!
//! `cargo bench -p sinsim-gui --bench live`. Flies the window's default scenario (100 Hz, the default
//! sensor errors and the INS beside) for 2 h of simulated time at 20× speed-up, in frames of 0.1 s (2 s of
//! flight, 200 samples each), with a turn or a climb every minute; each frame waits for the worker, so
//! the time measured is the whole work of the frame (UI thread and worker). Prints the median and the
//! worst frame of every 10-minute block.

use sinsim_gui::draft::Draft;
use sinsim_gui::live::Live;
use std::time::Instant;

fn main() {
    let base = Draft::default()
        .scenario()
        .expect("the default scenario is valid");
    let mut live = Live::new(&base);
    live.speedup = 20.0;
    let frame_dt = 0.1;
    let frames = (2.0 * 3600.0 / (frame_dt * live.speedup)).round() as usize;
    let commands = [
        "Turn left",
        "Cruise",
        "Climb",
        "Cruise",
        "Turn right",
        "Dive",
        "Cruise",
    ];
    let per_block = frames / 12;
    let mut times = Vec::with_capacity(frames);
    let start = Instant::now();
    for k in 0..frames {
        // A new command every simulated minute (30 frames of 2 s).
        if k % 30 == 0 {
            live.command(commands[(k / 30) % commands.len()]);
        }
        let t0 = Instant::now();
        live.frame(frame_dt);
        live.wait();
        let _ = live.take_result();
        times.push(t0.elapsed().as_secs_f64());
        if let Some(e) = live.error() {
            panic!("the live worker stopped: {e}");
        }
    }
    let total = start.elapsed().as_secs_f64();
    println!(
        "live: {:.0} s flown in {frames} frames, {} segments, {total:.2} s of work",
        live.t,
        live.recorded.len() + 1
    );
    println!("block (flight minutes)   median frame [ms]   worst frame [ms]");
    for (b, block) in times.chunks(per_block).enumerate() {
        let mut v = block.to_vec();
        v.sort_by(f64::total_cmp);
        println!(
            "{:>3}-{:<3}                 {:>8.2}            {:>8.2}",
            b * 10,
            (b + 1) * 10,
            v[v.len() / 2] * 1e3,
            v[v.len() - 1] * 1e3
        );
    }
}
