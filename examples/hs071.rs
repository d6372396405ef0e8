use tubewrap::nlp::{ConstraintKind::*, Nlp};
use tubewrap::sqp::{Settings, Sqp};
use tubewrap::stencil;
fn main() {
    stencil!(F<4>, |x| x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]);
    stencil!(C1<4>, |x| x[0] * x[1] * x[2] * x[3] - 25.0);
    stencil!(C2<4>, |x| x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3] - 40.0);
    let mut nlp = Nlp::new(4);
    for i in 0..4 {
        nlp.set_bounds(i, 1.0, 5.0);
    }
    let all = vec![([0, 1, 2, 3], ())];
    nlp.add_objective(F, all.clone());
    nlp.add_constraints("product", Inequality, C1, all.clone());
    nlp.add_constraints("sphere", Equality, C2, all);
    let sol = Sqp::new(Settings { verbose: true, max_iterations: 30, ..Default::default() }).solve(&nlp, &[1.0, 5.0, 5.0, 1.0]);
    println!("{:?} {:?} {:?}", sol.status, sol.x, sol.multipliers);
}
