// The prompts the user lines up (text and seconds each, editable, removable) and the bar under the
// view that shows the segments of the motion being played: one block per prompt, sized by its
// frames, the joins between them marked, the blend region hatched, the keyframes a request pinned
// (small ticks), and the playhead.

export class PromptList {
    constructor(listElement) { this.list = listElement; }

    add(text, seconds, {sent = false} = {}) {
        const li = document.createElement('li');
        if (sent) li.classList.add('sent');
        const textInput =
            Object.assign(document.createElement('input'), {type: 'text', value: text, className: 'text'});
        textInput.setAttribute('aria-label', 'prompt text');
        const secondsInput = Object.assign(document.createElement('input'), {
            type: 'number',
            value: String(seconds),
            min: '0.05',
            max: '3600',
            step: 'any',
            className: 'seconds'
        });
        secondsInput.setAttribute('aria-label', 'prompt seconds');
        const remove = Object.assign(
            document.createElement('button'),
            {type: 'button', textContent: '×', className: 'remove', title: 'remove'});
        remove.addEventListener('click', () => li.remove());
        li.append(textInput, secondsInput, remove);
        this.list.append(li);
        return li;
    }

    // [{text, seconds}] in order, blank texts left out.
    prompts() {
        return [...this.list.querySelectorAll('li')]
            .map((li) => ({
                     text: li.querySelector('.text').value.trim(),
                     seconds: Number(li.querySelector('.seconds').value)
                 }))
            .filter((p) => p.text);
    }

    // Live mode: prompts already sent to the stream cannot be edited any more.
    markSent() {
        for (const li of this.list.querySelectorAll('li')) {
            li.classList.add('sent');
            li.querySelectorAll('input, button').forEach((e) => {
                e.disabled = true;
            });
        }
    }

    unlock() {
        for (const li of this.list.querySelectorAll('li')) {
            li.classList.remove('sent');
            li.querySelectorAll('input, button').forEach((e) => {
                e.disabled = false;
            });
        }
    }
}

export class SegmentBar {
    constructor(element, onSeek) {
        this.element  = element;
        this.total    = 0;
        this.segments  = [];
        this.received  = 0;
        this.keyframes = [];
        element.addEventListener('click', (event) => {
            if (!this.total) return;
            const box = element.getBoundingClientRect();
            onSeek(Math.round(((event.clientX - box.left) / box.width) * (this.total - 1)));
        });
    }

    // segments: [{text, start_frame, end_frame, blend_frames?, pending?}]; total: frames the bar spans
    // (a live stream: the frames planned so far); received: frames that have arrived.
    // keyframes: output frames where the request pinned a pose; drawn as ticks, kept until changed.
    set(segments, total, received = total, keyframes = this.keyframes) {
        this.segments  = segments;
        this.total     = Math.max(total, 1);
        this.received  = received;
        this.keyframes = keyframes;
        this.draw();
    }

    draw() {
        const pct = (frame) => `${(100 * frame) / this.total}%`;
        this.element.replaceChildren();
        this.segments.forEach((s, i) => {
            const block         = document.createElement('div');
            block.className     = s.pending ? 'segment pending' : 'segment';
            block.style.left    = pct(s.start_frame);
            block.style.width   = pct(s.end_frame - s.start_frame);
            block.textContent   = s.text;
            block.title         = `${s.text}: frames ${s.start_frame}-${s.end_frame}`;
            block.dataset.start = s.start_frame;
            block.dataset.end   = s.end_frame;
            this.element.append(block);
            if (i > 0) {
                // The join: where this prompt takes over from the one before (paper 3.4).
                if (s.blend_frames > 0) {
                    const blend       = document.createElement('div');
                    blend.className   = 'blend';
                    const from        = Math.max(0, s.start_frame - s.blend_frames / 2);
                    blend.style.left  = pct(from);
                    blend.style.width = pct(Math.min(s.blend_frames, this.total - from));
                    this.element.append(blend);
                }
                const join         = document.createElement('div');
                join.className     = 'join';
                join.style.left    = pct(s.start_frame);
                join.title         = `join at frame ${s.start_frame}`;
                join.dataset.frame = s.start_frame;
                this.element.append(join);
            }
        });
        for (const frame of this.keyframes) {
            const tick         = document.createElement('div');
            tick.className     = 'keyframe';
            tick.style.left    = pct(frame);
            tick.title         = `keyframe at frame ${frame}`;
            tick.dataset.frame = frame;
            this.element.append(tick);
        }
        this.receivedBar             = document.createElement('div');
        this.receivedBar.className   = 'received';
        this.receivedBar.style.width = pct(this.received);
        this.playhead                = document.createElement('div');
        this.playhead.className      = 'playhead';
        this.element.append(this.receivedBar, this.playhead);
    }

    setPlayhead(frame) {
        if (this.playhead) this.playhead.style.left = `${(100 * frame) / this.total}%`;
    }
}
