// The viewer page: prompts -> `POST /v1/generate` -> a take played on the skeleton, or a live
// stream (`/v1/streams`) played as it arrives, with new prompts sent while it plays (docs/serve.md).
// A path clicked on the floor goes with Generate as the request's "path" (docs/viewer.md).
import * as api from './api.js';
import {Player} from './player.js';
import {SkeletonView} from './skeleton_view.js';
import {PromptList, SegmentBar} from './timeline.js';

const $ = (id) => document.getElementById(id);

const ui = {
    promptForm: $('prompt-form'),
    promptText: $('prompt-text'),
    promptSeconds: $('prompt-seconds'),
    seed: $('seed'),
    fps: $('fps'),
    loop: $('loop'),
    generate: $('generate'),
    live: $('live'),
    downloadBvh: $('download-bvh'),
    downloadJson: $('download-json'),
    status: $('status'),
    add: $('add-prompt'),
    play: $('play'),
    scrub: $('scrub'),
    clock: $('clock'),
    stage: $('stage'),
    modelInfo: $('model-info'),
    view: $('view'),
    drawPath: $('draw-path'),
    clearPath: $('clear-path'),
    pathInfo: $('path-info'),
};

const view    = new SkeletonView($('view'));
const prompts = new PromptList($('prompt-list'));
const bar     = new SegmentBar($('timeline'), (frame) => player.seek(frame));
const player  = new Player(showFrame);

// What is loaded: a generated take ({request, text, motion}) or a live stream; after a stream
// stops, lastStream keeps its frames for the JSON download.
let take       = null;
let live       = null;
let lastStream = null;
let busy       = false;
let mode       = null;  // "server" or "static" (api.js), once known
// The path to follow: [[x, z], ...] metres on the floor, as clicked; sent with Generate from 2 points.
let pathPoints = [];
let drawing    = false;

function setStatus(text, {error = false} = {}) {
    ui.status.textContent = text;
    ui.status.classList.toggle('error', error);
    ui.status.style.color = error ? '#ff7b72' : '';
}

function segments() { return take ? take.motion.segments : live ? live.segments : []; }

function showFrame(frame, {snap}) {
    const frames = player.frames;
    view.showPose(frames[frame], {snap});
    bar.setPlayhead(frame);
    ui.scrub.max         = String(Math.max(0, frames.length - 1));
    ui.scrub.value       = String(frame);
    const segment        = segments().find((s) => frame >= s.start_frame && frame < s.end_frame);
    ui.clock.textContent = `${frame + 1} / ${frames.length}  ${(frame / player.fps).toFixed(2)} s`;
    ui.clock.title = segment ? segment.text : '';
    // For the browser test and anyone scripting the page: what is on screen, as attributes.
    ui.stage.dataset.frame  = String(frame);
    ui.stage.dataset.frames = String(frames.length);
}

function updateButtons() {
    ui.generate.disabled = busy || !!live;
    ui.live.textContent  = live ? 'Stop live' : 'Live';
    ui.live.classList.toggle('live-on', !!live);
    ui.live.disabled         = (busy && !live) || mode === 'static';
    ui.downloadBvh.disabled  = busy || !take;
    ui.downloadJson.disabled = busy || !(take || (live || lastStream)?.frames.length);
    ui.play.disabled         = !player.frames.length;
    ui.scrub.disabled        = !player.frames.length;
    ui.add.textContent       = live ? 'Play next' : 'Add';
}

// The prompts of the list, plus what is typed in the box (so "type, Generate" works in one go).
function collectPrompts() {
    const text = ui.promptText.value.trim();
    if (text) {
        prompts.add(text, Number(ui.promptSeconds.value));
        ui.promptText.value = '';
    }
    return prompts.prompts();
}

function generateRequest(list) {
    const request = {
        prompts: list.map((p) => ({text: p.text, seconds: p.seconds})),
        seed: Number(ui.seed.value),
        fps: Number(ui.fps.value)
    };
    // With a path the take starts at its first point facing the second and ends at the last; its
    // length comes from the path, the prompts' seconds only share it out (docs/viewer.md).
    const path = pathPoints.length >= 2;
    if (path) request.path = {points: pathPoints.map(([x, z]) => [round(x), round(z)])};
    // A seamless loop is one prompt's (docs/composition.md) and stays where it is, so never with a
    // path (the server refuses the two together); playback repeats a take either way.
    if (ui.loop.checked && list.length === 1 && !path) request.loop = true;
    return request;
}

const round = (v) => Math.round(v * 1000) / 1000;  // millimetres: what a click can mean

// Drawing a path ------------------------------------------------------------------------------------

function pathLength(points) {
    let length = 0;
    for (let i = 1; i < points.length; i++)
        length += Math.hypot(points[i][0] - points[i - 1][0], points[i][1] - points[i - 1][1]);
    return length;
}

function showPathInfo() {
    const n = pathPoints.length;
    ui.pathInfo.textContent = !n ? (drawing ? 'click on the floor to add points' :
                                              'no path: the take goes where the prompts take it') :
        `${n} point${n === 1 ? '' : 's'}, ${pathLength(pathPoints).toFixed(2)} m` +
            (n < 2 ? ': one more to make a path' : drawing ? '' : '; Generate follows it');
    ui.drawPath.textContent = drawing ? 'Done' : 'Draw path';
    ui.drawPath.classList.toggle('drawing', drawing);
    ui.drawPath.setAttribute('aria-pressed', String(drawing));
    ui.view.classList.toggle('drawing', drawing);
    ui.clearPath.disabled = !n && !view.drawnPath;
    document.body.dataset.pathPoints = String(n);
}

function setDrawing(on) {
    drawing = on;
    // The camera follows the root while a take plays: hold it still while points go down.
    if (on) player.pause();
    showPathInfo();
}

function addPathPoint(x, z) {
    if (!drawing) return;
    const last = pathPoints[pathPoints.length - 1];
    if (last && Math.hypot(x - last[0], z - last[1]) < 0.05) return;  // a double click: one point
    pathPoints.push([x, z]);
    view.setDrawnPath(pathPoints);
    showPathInfo();
}

function removeLastPathPoint() {
    pathPoints.pop();
    view.setDrawnPath(pathPoints);
    showPathInfo();
}

function clearPath() {
    pathPoints = [];
    view.setDrawnPath(null);
    showPathInfo();
}

// The frames a take's request pinned poses at: provenance.request.keyframes, [{frame, joints}] or
// bare frame numbers (the request sent, where the answer does not repeat them).
function keyframesOf(motion, request) {
    const list = motion.provenance?.request?.keyframes ?? request?.keyframes ?? [];
    return (Array.isArray(list) ? list : [])
        .map((k) => (typeof k === 'number' ? k : k?.frame))
        .filter((f) => Number.isInteger(f) && f >= 0 && f < motion.n_frames);
}

async function generate() {
    const list = collectPrompts();
    if (!list.length) {
        setStatus('Type a prompt first.', {error: true});
        return;
    }
    const request = generateRequest(list);
    busy          = true;
    updateButtons();
    setStatus(`Generating ${list.length} prompt(s)…`);
    const started = performance.now();
    try {
        const text   = await api.generateJson(request);
        const motion = JSON.parse(text);
        take         = {request, text, motion};
        lastStream   = null;
        view.setSkeleton(motion.skeleton);
        view.setPath(motion.joints);
        // The path the server followed, as its provenance records it (else the one sent), stays on
        // the floor while the take plays.
        const followed = motion.provenance?.request?.path?.points ?? request.path?.points;
        if (followed) view.setDrawnPath(followed);
        showPathInfo();
        bar.set(motion.segments, motion.n_frames, motion.n_frames, keyframesOf(motion, request));
        player.loop = ui.loop.checked;
        player.load(motion.joints, motion.fps);
        player.play();
        const joins = Math.max(0, motion.segments.length - 1);
        setStatus(
            `${motion.n_frames} frames (${(motion.n_frames / motion.fps).toFixed(1)} s at ${
                motion.fps} fps), ` +
            `${motion.segments.length} segment(s), ${joins} join(s); ` +
            `${((performance.now() - started) / 1000).toFixed(1)} s.`);
        document.body.dataset.state = 'playing';
    } catch (error) {
        setStatus(`Generate failed: ${error.message}`, {error: true});
    } finally {
        busy = false;
        updateButtons();
    }
}

// Live mode --------------------------------------------------------------------------------------

// A prompt of the list after the first is sent when the one before has played its seconds; the
// server starts a new prompt about 1 s after it arrives, hence the lead.
const SEND_LEAD_SECONDS = 1;

async function startLive() {
    const list = collectPrompts();
    if (!list.length) {
        setStatus('Type a prompt first.', {error: true});
        return;
    }
    take             = null;
    lastStream       = null;
    const controller = new AbortController();

    live = {
        text: list[0].text,  // the prompt it starts with
        id: null,
        controller,
        frames: [],
        segments: [],
        fps: Number(ui.fps.value),
        skeleton: null,
        queue: list.slice(1),  // the list's later prompts, sent in turn (sendQueued)
        current: {start: 0, seconds: list[0].seconds},
        sending: false,
        joins: [],  // the server's `segment` events: {segment, text, start}
    };
    prompts.markSent();
    busy = true;
    updateButtons();
    setStatus(`Starting a stream of "${list[0].text}"…`);
    try {
        const stream = await api.startStream(
            {text: list[0].text, seed: Number(ui.seed.value), fps: Number(ui.fps.value)});
        if (!live || live.controller !== controller) return;
        live.id  = stream.id;
        live.fps = stream.fps || live.fps;
        busy     = false;
        updateButtons();
        setStatus(`Live: "${list[0].text}". Add the next prompt while it plays.`);
        document.body.dataset.state = 'live';
        await api.readStream(stream.id, (name, data) => onStreamEvent(live, name, data), controller.signal);
        if (live && live.controller === controller) endLive('the server ended the stream');
    } catch (error) {
        if (error.name === 'AbortError') return;
        if (live && live.controller === controller) endLive(`stream failed: ${error.message}`, {error: true});
    }
}

function onStreamEvent(stream, name, data) {
    if (stream !== live) return;
    if (name === 'meta') {
        stream.fps      = data.fps || stream.fps;
        stream.skeleton = data.skeleton;
        view.setSkeleton(data.skeleton);
        view.setPath(null);
        player.loop = false;
        player.load(stream.frames, stream.fps, {growing: true});
        player.play();
    } else if (name === 'frame') {
        stream.frames[data.i] = data.joints;
        const last            = stream.segments[stream.segments.length - 1];
        if (!last || last.segment !== data.segment) {
            // A frame may name its prompt; else the `segment` event (or the stream's start) did.
            const text = data.text ?? stream.joins.find((j) => j.segment === data.segment)?.text ??
                last?.text ?? stream.text;
            stream.segments.push({segment: data.segment, text, start_frame: data.i, end_frame: data.i + 1});
        } else {
            last.end_frame = data.i + 1;
        }
        player.grew();
        ui.stage.dataset.received = String(stream.frames.length);
        if (data.i % 5 === 0) drawLiveBar(stream);
        sendQueued(stream, data.i);
        updateButtons();
    } else if (name === 'segment') {
        stream.joins.push(data);
        drawLiveBar(stream);
    } else if (name === 'end') {
        endLive(`stream ended (${data.reason || 'done'})`);
    }
}

function drawLiveBar(stream) {
    // Prompts the server has placed ahead of the frames received so far: drawn as pending, joins marked.
    const pending =
        stream.joins.filter((j) => j.start >= stream.frames.length)
            .map(
                (j) =>
                    ({text: j.text, start_frame: j.start, end_frame: j.start + stream.fps, pending: true}));
    const shown = [...stream.segments, ...pending];
    const end   = shown.reduce((m, s) => Math.max(m, s.end_frame), stream.frames.length);
    // Room for one more second, so the newest frames are not pinned to the right edge.
    bar.set(shown, end + stream.fps, stream.frames.length, []);
    ui.stage.dataset.segments = String(stream.segments.length);
}

function sendQueued(stream, frame) {
    if (!stream.queue.length || stream.sending || !stream.id) return;
    const due = stream.current.start + (stream.current.seconds - SEND_LEAD_SECONDS) * stream.fps;
    if (frame >= due) sendPrompt(stream, stream.queue.shift());
}

async function sendPrompt(stream, prompt) {
    stream.sending = true;
    try {
        const answer   = await api.addStreamPrompt(stream.id, {text: prompt.text});
        stream.current = {start: answer.start, seconds: prompt.seconds};
        setStatus(`Live: "${prompt.text}" from frame ${answer.start}.`);
    } catch (error) {
        setStatus(`Could not add "${prompt.text}": ${error.message}`, {error: true});
    } finally {
        stream.sending = false;
    }
}

// The user adds a prompt while the stream plays: it goes next, at once unless prompts of the
// list are still waiting their turn.
function addLivePrompt(text, seconds) {
    prompts.add(text, seconds, {sent: true});
    prompts.markSent();
    if (live.queue.length || live.sending || !live.id)
        live.queue.push({text, seconds});
    else
        sendPrompt(live, {text, seconds});
}

function endLive(reason, {error = false} = {}) {
    if (!live) return;
    const stream = live;
    live         = null;
    stream.controller.abort();
    if (stream.id) api.stopStream(stream.id);
    player.growing = false;
    if (stream.frames.length) drawLiveBar(stream);
    // Keep what arrived on screen and downloadable until the next Generate or Live.
    lastStream = stream;
    prompts.unlock();
    busy = false;
    updateButtons();
    setStatus(`Live stopped: ${reason}; ${stream.frames.length} frames received.`, {error});
    document.body.dataset.state = 'stopped';
}

// Downloads -------------------------------------------------------------------------------------

function save(blob, name) {
    const a = Object.assign(document.createElement('a'), {href: URL.createObjectURL(blob), download: name});
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}

function fileStem() {
    const first = segments()[0]?.text || lastStream?.segments[0]?.text || 'motion';
    return first.toLowerCase().replace(/[^a-z0-9]+/g, '_').replace(/^_|_$/g, '').slice(0, 40) || 'motion';
}

async function downloadBvh() {
    if (!take) return;
    busy = true;
    updateButtons();
    setStatus('Writing the BVH…');
    try {
        // Same request and seed: the server answers the same motion as the JSON, as a BVH.
        save(await api.generateBvh(take.request), `${fileStem()}.bvh`);
        setStatus('BVH downloaded.');
    } catch (error) {
        setStatus(`BVH failed: ${error.message}`, {error: true});
    } finally {
        busy = false;
        updateButtons();
    }
}

function downloadJson() {
    if (take) {
        save(new Blob([take.text], {type: 'application/json'}), `${fileStem()}.json`);
        return;
    }
    const stream = live || lastStream;
    if (!stream || !stream.frames.length) return;
    // The frames of a stream in the same `.json` motion format (docs/formats.md).
    const motion = {
        format: 'phasefusion-motion',
        format_version: 1,
        fps: stream.fps,
        n_frames: stream.frames.length,
        units: 'm',
        up: 'y',
        skeleton: stream.skeleton,
        segments: stream.segments.map(({text, start_frame, end_frame}) => ({text, start_frame, end_frame})),
        provenance: {source: 'phasefusion serve stream', stream: stream.id},
        joints: stream.frames
    };
    save(new Blob([JSON.stringify(motion)], {type: 'application/json'}), `${fileStem()}_live.json`);
}

// Wiring ----------------------------------------------------------------------------------------

ui.promptForm.addEventListener('submit', (event) => {
    event.preventDefault();
    const text = ui.promptText.value.trim();
    if (!text) return;
    const seconds       = Number(ui.promptSeconds.value);
    ui.promptText.value = '';
    if (live)
        addLivePrompt(text, seconds);
    else
        prompts.add(text, seconds);
});
ui.generate.addEventListener('click', () => {
    if (drawing) setDrawing(false);
    generate();
});
ui.drawPath.addEventListener('click', () => setDrawing(!drawing));
ui.clearPath.addEventListener('click', clearPath);
view.onFloorClick = addPathPoint;
ui.live.addEventListener('click', () => (live ? endLive('stopped by the user') : startLive()));
ui.downloadBvh.addEventListener('click', downloadBvh);
ui.downloadJson.addEventListener('click', downloadJson);
ui.play.addEventListener('click', () => {
    player.toggle();
    ui.play.textContent = player.playing ? 'Pause' : 'Play';
});
ui.scrub.addEventListener('input', () => {
    player.pause();
    player.seek(Number(ui.scrub.value));
});
ui.loop.addEventListener('change', () => {
    player.loop = ui.loop.checked;
});
document.addEventListener('keydown', (event) => {
    const typing = event.target instanceof HTMLInputElement || event.target instanceof HTMLSelectElement ||
        event.target instanceof HTMLButtonElement;
    if (event.code === 'Space' && !typing) {
        event.preventDefault();
        player.toggle();
    }
    if (event.key === 'Escape' && drawing) setDrawing(false);
    const editing = event.target instanceof HTMLInputElement || event.target instanceof HTMLSelectElement;
    if (event.key === 'Backspace' && drawing && !editing) {
        event.preventDefault();
        removeLastPathPoint();
    }
});
// The button follows the player, which also stops by itself at the end of a take.
setInterval(() => {
    ui.play.textContent      = player.playing ? 'Pause' : 'Play';
    ui.stage.dataset.playing = String(player.playing);
}, 100);

// The server's model and limits, or in static mode the model the worker loaded (api.js).
api.connection
    .then(({mode: m, model}) => {
        mode                       = m;
        document.body.dataset.mode = m;
        if (m === 'static') {
            ui.modelInfo.textContent = `model: ${model.name} · in this browser (WebAssembly${
                model.variant === 'simd' ? ' SIMD' : ''})`;
            ui.modelInfo.title =
                `phasefusion ${model.version}; no server: the motion is made on this machine`;
            ui.live.title = 'Live mode needs phasefusion serve';
            updateButtons();
            return;
        }
        const licence            = model.licence ? ` · ${model.licence.split(':')[0]}` : '';
        ui.modelInfo.textContent = `model: ${model.name}${licence}`;
        ui.modelInfo.title = model.licence || '';
        if (model.limits) {
            ui.promptSeconds.max = String(model.limits.max_seconds);
            ui.fps.querySelectorAll('option').forEach((o) => {
                o.disabled = Number(o.value) > model.limits.max_fps;
            });
        }
        if (model.defaults?.fps) ui.fps.value = String(model.defaults.fps);
        if (Number.isInteger(model.defaults?.seed)) ui.seed.value = String(model.defaults.seed);
        if (model.skeleton) view.setSkeleton(model.skeleton);
    })
    .catch(
        (error) => setStatus(
            `No server answered /v1/model, and static mode failed: ${error.message}`, {error: true}));

updateButtons();
showPathInfo();
document.body.dataset.state = 'ready';
// For debugging from the browser's console.
window.pfViewer = {
    view,
    player,
    get take() { return take; },
    get live() { return live; },
    get path() { return pathPoints.map((p) => [...p]); },  // the drawn path, [[x, z], ...]
    get drawing() { return drawing; },
    // Where a floor point [x, z] is on the page (client pixels), for scripted clicks.
    screenPoint: (x, z) => view.screenPoint([x, 0, z])
};
