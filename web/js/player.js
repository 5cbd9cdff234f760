// The playback clock: which frame of a (possibly still growing) list of poses is shown when.
// Plays in real time at the motion's fps; at the end it wraps (loop), waits for more frames (a live
// stream) or stops.
export class Player {
    constructor(onFrame) {
        this.onFrame  = onFrame;  // (frameIndex, {snap}) => void
        this.frames   = [];
        this.fps      = 20;
        this.loop     = false;
        this.growing  = false;  // a live stream: more frames may come, so the end is a wait
        this.playing  = false;
        this.position = 0;  // in frames, fractional between ticks
        this.shown    = -1;
        this.last     = null;
        requestAnimationFrame((t) => this.tick(t));
    }

    load(frames, fps, {growing = false} = {}) {
        this.frames   = frames;
        this.fps      = fps;
        this.growing  = growing;
        this.position = 0;
        this.shown    = -1;
        this.show({snap: true});
    }

    // Frames were appended to `this.frames` (a live stream).
    grew() {
        if (this.shown < 0) this.show({snap: true});
    }

    get frame() { return Math.min(Math.floor(this.position), Math.max(0, this.frames.length - 1)); }

    play() {
        if (!this.frames.length && !this.growing) return;
        if (!this.growing && !this.loop && this.frame >= this.frames.length - 1) this.position = 0;
        this.playing = true;
        this.last    = null;
    }

    pause() { this.playing = false; }

    toggle() { this.playing ? this.pause() : this.play(); }

    seek(frame) {
        this.position = Math.max(0, Math.min(frame, this.frames.length - 1));
        this.show({snap: true});
    }

    tick(now) {
        requestAnimationFrame((t) => this.tick(t));
        const dt  = this.last === null ? 0 : Math.min((now - this.last) / 1000, 0.25);
        this.last = now;
        if (!this.playing || !this.frames.length) return;
        this.position += dt * this.fps;
        const n = this.frames.length;
        if (this.position > n - 1) {
            if (this.growing) {
                this.position = n - 1;  // hold the last pose until the stream sends more
            } else if (this.loop) {
                this.position %= n;
            } else {
                this.position = n - 1;
                this.playing  = false;
            }
        }
        this.show();
    }

    show({snap = false} = {}) {
        if (!this.frames.length) return;
        const f = this.frame;
        if (f === this.shown && !snap) return;
        // A wrap (loop) jumps back to the start: move the camera there at once.
        const jumped = this.shown >= 0 && (f < this.shown || f - this.shown > this.fps);
        this.shown   = f;
        this.onFrame(f, {snap: snap || jumped});
    }
}
