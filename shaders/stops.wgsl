// Twin of src/physics/stops.rs `stop_contact` (Eq. 3.110–3.111), with and without `no_pull`. The retraction (`engaged`) is
// a function of the hub speed alone and arrives with the lane inputs.

struct StopPair {
    lower_rad: real,
    upper_rad: real,
}

struct StopLaw {
    stiffness_n_m: real,
    damping_n_s_m: real,
    contact_arm_m: real,
    // 1: clamp the force at zero (`StopLaw::no_pull`); 0: Eq. 3.110 as printed.
    no_pull: real,
}

struct StopContact {
    moment_nm: real,
    penetration_m: real,
}

fn stop_contact(law: StopLaw, stops: StopPair, angle_rad: real, rate_rad_s: real, engaged: real) -> StopContact {
    let r = law.contact_arm_m;
    var penetration: real;
    var rate: real;
    var sign: real;
    if angle_rad < stops.lower_rad {
        penetration = r * (stops.lower_rad - angle_rad);
        rate = -r * rate_rad_s;
        sign = 1.0;
    } else if angle_rad > stops.upper_rad {
        penetration = r * (angle_rad - stops.upper_rad);
        rate = r * rate_rad_s;
        sign = -1.0;
    } else {
        return StopContact(0.0, 0.0);
    }
    var force = law.stiffness_n_m * penetration + law.damping_n_s_m * rate;
    if law.no_pull != 0.0 {
        force = max(force, 0.0);
    }
    return StopContact(sign * engaged * r * force, select(0.0, penetration, engaged > 0.0));
}
