//! Where does linkdyn's Radau5 without the dense-output step bound lose accuracy? Prints
//! the largest current errors, their times and the step that contains them, for
//! EI = 47.4e3, undeformed start with ζ = 0.002 (or `--quasi-static`), rtol = 1e-6.
use linkdyn::integration::{OdeSystem, Radau5, RadauOptions};
use linkdyn::model::Model;
use linkdyn::scenario::{InitialDeflection, Scenario};
use linkdyn::simulation::{simulate, ConstantSpeed};
use nalgebra::DVector;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let qs = args.iter().any(|a| a == "--quasi-static");
    let ei: f64 = args
        .iter()
        .position(|a| a == "--ei")
        .map(|i| args[i + 1].parse().unwrap())
        .unwrap_or(47.4e3);
    let rtol: f64 = args
        .iter()
        .position(|a| a == "--rtol")
        .map(|i| args[i + 1].parse().unwrap())
        .unwrap_or(1e-6);
    let mut s = Scenario::flexible(ei);
    if !qs {
        s.initial.deflection = InitialDeflection::Undeformed;
        s.set_all_links(|l| l.modal_damping = 0.002);
    }
    s.simulation.rtol = 1e-11;
    let model = Model::new(&s).unwrap();
    let reference = simulate(&model, &mut |_| {}).unwrap();
    let sys = ConstantSpeed::new(&model);
    let nx = sys.dimension();
    let ny = nx / 2;
    let freqs: Vec<f64> = model
        .links()
        .iter()
        .flat_map(|l| l.natural_frequencies().to_vec())
        .collect();
    println!("modal frequencies (rad/s): {freqs:.1?}");
    let scale = sys.state_scale();
    let mut x0 = DVector::zeros(nx);
    for (k, (_, col)) in reference.series.modal.iter().enumerate() {
        x0[k] = col[0];
    }
    if qs {
        println!("(quasi-static: ẏ(0) = 0 here, so compare only the no-bound/bound difference)");
    }
    let mut results = Vec::new();
    for max_step in [
        f64::INFINITY,
        linkdyn::simulation::dense_output_step_bound(rtol, model.drive.speed),
    ] {
        let opts = RadauOptions {
            rtol,
            atol: rtol,
            scale: Some(scale.clone()),
            max_step,
            ..RadauOptions::default()
        };
        let mut solver = Radau5::new(ConstantSpeed::new(&model), 0.0, x0.clone(), opts).unwrap();
        let times = &reference.series.t;
        let mut cur = vec![f64::NAN; times.len()];
        let mut step_of = vec![(0.0, 0.0); times.len()];
        let mut dense = DVector::zeros(nx);
        let mut next = 1;
        let mut steps = Vec::new();
        while next < times.len() {
            let t_new = solver.step(2.0).unwrap();
            let t_old = solver.t_previous();
            steps.push((t_old, t_new - t_old));
            while next < times.len() && times[next] <= t_new {
                solver.interpolate(times[next], &mut dense);
                let sys = solver.system_mut();
                sys.evaluate(
                    times[next],
                    &dense.as_slice()[..ny],
                    &dense.as_slice()[ny..],
                )
                .unwrap();
                cur[next] = model
                    .motor
                    .current_for_torque(sys.torque(), model.drive.speed, 0.0);
                step_of[next] = (t_old, t_new - t_old);
                next += 1;
            }
        }
        let hmax = steps.iter().map(|s| s.1).fold(0.0, f64::max);
        let big: Vec<_> = steps.iter().filter(|s| s.1 > 1e-3).collect();
        println!(
            "\nmax_step = {max_step:e}: {} steps, largest h = {hmax:.3e}, {} steps with h > 1 ms",
            steps.len(),
            big.len()
        );
        for s in big.iter().take(10) {
            println!("  step at t = {:.5}, h = {:.3e}", s.0, s.1);
        }
        let mut err: Vec<(f64, usize)> = (1..times.len())
            .map(|k| ((cur[k] - reference.series.current[k]).abs(), k))
            .collect();
        err.sort_by(|a, b| b.0.partial_cmp(&a.0).unwrap());
        for &(e, k) in err.iter().take(5) {
            println!(
                "  |Δi| = {e:.3e} A at t = {:.4} (in step t = {:.5}, h = {:.3e})",
                times[k], step_of[k].0, step_of[k].1
            );
        }
        // Error at output times that are (nearly) step ends vs inside large steps.
        let inside_big = (1..times.len())
            .filter(|&k| step_of[k].1 > 1e-3)
            .map(|k| (cur[k] - reference.series.current[k]).abs())
            .fold(0.0, f64::max);
        let elsewhere = (1..times.len())
            .filter(|&k| step_of[k].1 <= 1e-3)
            .map(|k| (cur[k] - reference.series.current[k]).abs())
            .fold(0.0, f64::max);
        println!(
            "  max error inside steps > 1 ms: {inside_big:.3e} A; elsewhere {elsewhere:.3e} A"
        );
        results.push(cur);
    }
}
