// Twin of src/physics/stops.rs `stop_contact` (Eq. 3.110–3.111), with and without `no_pull`. The retraction (`engaged`) is
// a function of the hub speed alone and arrives with the lane inputs.

struct StopPair {
    lower_rad: f64,
    upper_rad: f64,
}

struct StopLaw {
    stiffness_n_m: f64,
    damping_n_s_m: f64,
    contact_arm_m: f64,
    // 1: clamp the force at zero (`StopLaw::no_pull`); 0: Eq. 3.110 as printed.
    no_pull: f64,
}

struct StopContact {
    moment_nm: f64,
    penetration_m: f64,
}

fn stop_contact(law: StopLaw, stops: StopPair, angle_rad: f64, rate_rad_s: f64, engaged: f64) -> StopContact {
    let r = law.contact_arm_m;
    var penetration: f64;
    var rate: f64;
    var sign: f64;
    if angle_rad < stops.lower_rad {
        penetration = r * (stops.lower_rad - angle_rad);
        rate = -r * rate_rad_s;
        sign = 1.0lf;
    } else if angle_rad > stops.upper_rad {
        penetration = r * (angle_rad - stops.upper_rad);
        rate = r * rate_rad_s;
        sign = -1.0lf;
    } else {
        return StopContact(0.0lf, 0.0lf);
    }
    var force = law.stiffness_n_m * penetration + law.damping_n_s_m * rate;
    if law.no_pull != 0.0lf {
        force = max(force, 0.0lf);
    }
    return StopContact(sign * engaged * r * force, select(0.0lf, penetration, engaged > 0.0lf));
}
