// Chop: during the drag the cutting edge hacks back and forth along the scoop's ẑ (the normal
// of its bottom plate, the open side), z(t) = A·sin(ω (t − t1)), starting at the drag's start
// t1 so the edge leaves the end of penetration without a jump. No offset while penetrating.
// Over the scoop rotation the compiler unwinds the value at t2 to zero.
//
//     use std::primitives::chop;
//     routine r { ..., chop { amplitude: 1 cm, frequency: 2*pi rad/s } }

fn params() {
    #{ amplitude: "m", frequency: "rad/s" }
}

fn offset(t, phase, p) {
    if phase.name != "drag" {
        return #{};
    }
    #{ z: p.amplitude * sin(p.frequency * (t - phase.t1)) }
}
