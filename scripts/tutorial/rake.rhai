// Rake: rock the scoop's pitch during the drag, pitch(t) = amplitude·sin(frequency·(t − t1)),
// so the cutting edge digs in and lifts out as it travels. No offset while penetrating.

fn params() {
    #{ amplitude: "rad", frequency: "rad/s" }
}

fn offset(t, phase, p) {
    if phase.name != "drag" {
        return #{};
    }
    #{ pitch: p.amplitude * sin(p.frequency * (t - phase.t1)) }
}
