use tubewrap::problems::hanging_chain;
use tubewrap::sqp::{Settings, Sqp};
fn main() {
    let nh: usize = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(50);
    let (nlp, x0) = hanging_chain(1.0, 3.0, 4.0, nh);
    let sol = Sqp::new(Settings { verbose: true, max_iterations: 40, ..Default::default() }).solve(&nlp, &x0);
    for h in sol.history.iter().take(12) { println!("{} alpha {} delta {} el {} qpit {}", h.iteration, h.step_length, h.delta, h.elastic, h.qp_iterations); }
    println!("{:?} {} {:?} {:.3}ms", sol.status, sol.objective, sol.timing, sol.timing.total*1e3);
}
