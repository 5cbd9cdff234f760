#!/usr/bin/env node
// Drawing a path in the viewer (issue 33): starts `phasefusion serve --port 0`, opens the page in
// Debian's headless Chromium through playwright-core (web/node_modules) and, as a user would: turns
// the camera by a drag (which must add no point), draws a five-point path by mouse clicks on the
// floor, ends drawing with Escape, generates "a person walks forward" along it, and checks that the
// request carried the path, that the answer's root (joint 0, x and z) stays near the drawn polyline
// (mean distance under 0.15 m, the last frame within 0.3 m of the last point) and that the path stays
// drawn on the floor while the take plays (canvas pixels of its colour); then that keyframes the
// answer lists are ticks on the timeline, and that Clear path removes the path. Fails (never skips)
// when Chromium or web/node_modules is missing.
//
//   node tests/browser/path_test.mjs --binary build/phasefusion --out build/tests/browser/path
//       [--screenshot docs/figures/viewer_path.png] [--url http://127.0.0.1:PORT (a running server)]
//       [--web-dir DIR (serve's --web-dir; default: web/ beside the binary, where the build puts it)]
// PF_VIEWER_PATH_SCREENSHOT=PATH does what --screenshot does. Without either, the screenshot goes to
// OUT/viewer_path.png only: the test never writes into the source tree unless asked.
import fs from 'node:fs';
import path from 'node:path';

import {
    expect, loadPlaywright, makeLog, parseServerTestArgs, runTest, startServer, stopServer, until, waitForHealth
} from './browser_harness.mjs';

const log = makeLog('path_test');

// The path the test clicks, metres on the floor [x, z]: about 4.8 m, turns of 10 to 30 degrees.
const kPath = [[-2.0, 0.5], [-0.8, 0.8], [0.4, 0.5], [1.4, -0.2], [2.2, -1.0]];
const kMeanLimit = 0.15;  // metres: the root's mean distance from the drawn polyline
const kLastLimit = 0.3;   // metres: the last frame's root from the last point

// Distance from point p to the polyline through `points` ([x, z] each).
function distanceToPolyline([px, pz], points) {
    let best = Infinity;
    for (let i = 1; i < points.length; i++) {
        const [ax, az] = points[i - 1];
        const [bx, bz] = points[i];
        const dx       = bx - ax;
        const dz       = bz - az;
        const t = Math.max(0, Math.min(1, ((px - ax) * dx + (pz - az) * dz) / (dx * dx + dz * dz || 1)));
        best    = Math.min(best, Math.hypot(px - (ax + t * dx), pz - (az + t * dz)));
    }
    return best;
}

// Canvas pixels of the drawn path's colour (0xffb347, the timeline's join orange), shaded by the fog.
function pathPixels(page) {
    return page.evaluate(() => {
        const gl = document.querySelector('#view canvas');
        const c  = Object.assign(document.createElement('canvas'), {width: gl.width, height: gl.height});
        const g  = c.getContext('2d');
        g.drawImage(gl, 0, 0);
        const d = g.getImageData(0, 0, c.width, c.height).data;
        let n   = 0;
        for (let i = 0; i < d.length; i += 4)
            if (d[i] > 150 && d[i + 1] > 0.55 * d[i] && d[i + 1] < 0.85 * d[i] && d[i + 2] < 0.55 * d[i]) n++;
        return n;
    });
}

async function run(args) {
    expect(
        fs.existsSync(args.chromium),
        `${args.chromium} is missing: install Debian's chromium (scripts/install-deps.sh does), or set PF_CHROMIUM`);
    const {chromium} = loadPlaywright();
    fs.mkdirSync(args.out, {recursive: true});

    let server       = null;
    let browser      = null;
    let page         = null;
    const pageErrors = [];
    const onExit = () => server?.child.kill('SIGKILL');  // also when the test dies half-way
    process.on('exit', onExit);
    try {
        let url = args.url;
        if (!url) {
            server = startServer(args.binary, args['web-dir'], args.out);
            url    = await server.url;
        }
        await waitForHealth(url);
        log(`server up at ${url}`);

        browser = await chromium.launch({
            executablePath: args.chromium,
            headless: true,
            // Root needs --no-sandbox; WebGL runs on SwiftShader, the CPU rasteriser, without a GPU.
            args: [
                '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
                '--ignore-gpu-blocklist'
            ],
        });
        const context = await browser.newContext({viewport: {width: 1200, height: 700}});
        page          = await context.newPage();
        page.on('pageerror', (error) => pageErrors.push(`page error: ${error.message}`));
        page.on('console', (m) => m.type() === 'error' && pageErrors.push(`console error: ${m.text()}`));
        // The body of each POST /v1/generate the page sends.
        const sent = [];
        page.on('request', (r) => {
            if (r.method() === 'POST' && r.url().endsWith('/v1/generate'))
                sent.push(JSON.parse(r.postData()));
        });
        await page.goto(`${url}/`);
        await until(
            page, 'the page shows the model from /v1/model',
            () => /^model: \S/.test(document.getElementById('model-info').textContent));
        log('page loaded');

        // --- draw mode; a drag turns the camera (looking down more) and adds no point -------------
        await page.click('#draw-path');
        expect(await page.evaluate(() => window.pfViewer.drawing), 'Draw path did not start drawing');
        const box = await page.locator('#view canvas').boundingBox();
        const cx  = box.x + box.width / 2;
        const cy  = box.y + box.height / 2;
        const pitch = () => page.evaluate(() => window.pfViewer.view.orbit.phi);
        const pitchBefore = await pitch();
        await page.mouse.move(cx, cy - 60);
        await page.mouse.down();
        for (let i = 1; i <= 10; i++) await page.mouse.move(cx - 3 * i, cy - 60 + 12 * i);
        await page.mouse.up();
        await page.mouse.move(cx, cy);
        await page.mouse.wheel(0, 250);  // and back a little, so the whole path is in view
        await page.waitForTimeout(200);
        const afterDrag = await page.evaluate(() => window.pfViewer.path.length);
        const pitchAfter = await pitch();
        log(`a drag turned the camera from ${(pitchBefore * 180 / Math.PI).toFixed(0)} to ${
                (pitchAfter * 180 / Math.PI).toFixed(0)} degrees from the vertical; ${afterDrag} points`);
        expect(pitchAfter < pitchBefore - 0.3, 'the drag did not turn the camera down towards the floor');
        expect(afterDrag === 0, `a drag of the camera added ${afterDrag} path point(s)`);

        // --- the path, one click per point where the page's camera draws that floor point -----------
        for (const [x, z] of kPath) {
            const at = await page.evaluate(([px, pz]) => window.pfViewer.screenPoint(px, pz), [x, z]);
            expect(
                at.visible && at.x > box.x && at.x < box.x + box.width && at.y > box.y &&
                    at.y < box.y + box.height,
                `the floor point (${x}, ${z}) is not in view ` +
                    `(page point ${at.x.toFixed(0)}, ${at.y.toFixed(0)})`);
            await page.mouse.click(at.x, at.y);
        }
        // One point too many, taken back with Backspace.
        const extra = await page.evaluate(() => window.pfViewer.screenPoint(0, -1));
        await page.mouse.click(extra.x, extra.y);
        const withExtra = await page.evaluate(() => window.pfViewer.path.length);
        await page.keyboard.press('Backspace');
        const drawn = await page.evaluate(() => window.pfViewer.path);
        expect(
            withExtra === kPath.length + 1 && drawn.length === kPath.length,
            `a sixth click made ${withExtra} points and Backspace left ${drawn.length}`);
        const aimedAt = (p, i) => (kPath[i] ? Math.hypot(p[0] - kPath[i][0], p[1] - kPath[i][1]) : Infinity);
        const clickError = Math.max(...drawn.map(aimedAt));
        const shown = JSON.stringify(drawn.map((p) => p.map((v) => +v.toFixed(3))));
        log(`drawn by ${kPath.length} clicks: ${shown}` +
            ` (at most ${(100 * clickError).toFixed(1)} cm from the points aimed at)`);
        expect(drawn.length === kPath.length, `${kPath.length} clicks made ${drawn.length} path points`);
        expect(clickError < 0.05, `a click landed ${clickError.toFixed(3)} m from the floor point aimed at`);
        const info = await page.textContent('#path-info');
        expect(/^5 points, 4\.\d\d m/.test(info), `the path info says "${info}"`);
        await page.keyboard.press('Escape');
        expect(!(await page.evaluate(() => window.pfViewer.drawing)), 'Escape did not end drawing');
        await page.mouse.click(cx, cy);  // not drawing: a click on the floor adds nothing
        expect(
            (await page.evaluate(() => window.pfViewer.path.length)) === kPath.length,
            'a click after Escape added a path point');

        // --- Generate along it ---------------------------------------------------------------------
        await page.fill('#prompt-text', 'a person walks forward');
        await page.fill('#prompt-seconds', '4');
        await page.click('#generate');
        await until(
            page, 'Generate answers', () => document.body.dataset.state === 'playing' ||
                document.getElementById('status').classList.contains('error'),
            null, 60000);
        const status = await page.textContent('#status');
        expect(
            (await page.evaluate(() => document.body.dataset.state)) === 'playing',
            `Generate did not play a take: "${status}"`);
        expect(sent.length === 1, `the page sent ${sent.length} POST /v1/generate, expected 1`);
        const points = sent[0].path?.points;
        expect(
            Array.isArray(points) && points.length === drawn.length &&
                points.every((p, i) => Math.hypot(p[0] - drawn[i][0], p[1] - drawn[i][1]) < 0.002),
            `the request's "path" is ${JSON.stringify(sent[0].path)}, not the drawn path`);
        const motion = await page.evaluate(() => {
            const m = window.pfViewer.take.motion;
            return {
                fps: m.fps,
                n_frames: m.n_frames,
                root: m.joints.map((f) => [f[0][0], f[0][2]]),
                provenancePath: m.provenance?.request?.path ?? null
            };
        });
        const distances = motion.root.map((p) => distanceToPolyline(p, points));
        const mean      = distances.reduce((a, b) => a + b, 0) / distances.length;
        const max       = Math.max(...distances);
        const last      = motion.root.at(-1);
        const lastGap   = Math.hypot(last[0] - points.at(-1)[0], last[1] - points.at(-1)[1]);
        const firstGap  = Math.hypot(motion.root[0][0] - points[0][0], motion.root[0][1] - points[0][1]);
        log(`take: ${motion.n_frames} frames at ${motion.fps} fps; root from the drawn path: mean ${
                mean.toFixed(3)} m, max ${max.toFixed(3)} m; first frame ${firstGap.toFixed(3)} m from ` +
            `the first point, last frame ${lastGap.toFixed(3)} m from the last`);
        expect(
            mean < kMeanLimit,
            `the root's mean distance from the path is ${mean.toFixed(3)} m (limit ${kMeanLimit})`);
        expect(
            lastGap < kLastLimit,
            `the last frame's root is ${lastGap.toFixed(3)} m from the last point (limit ${kLastLimit})`);

        // --- the path stays on the floor while the take plays -----------------------------------------
        await until(
            page, 'playback reaches half-way',
            (n) => Number(document.getElementById('stage').dataset.frame) >= n / 2, motion.n_frames, 30000);
        const orange = await pathPixels(page);
        log(`half-way: ${orange} pixels of the path's colour on the canvas`);
        expect(orange > 300, `the drawn path is hardly on screen while the take plays (${orange} pixels)`);

        // What the answer says it followed (the page draws that one).
        expect(
            motion.provenancePath && Array.isArray(motion.provenancePath.points),
            'the answer\'s provenance.request has no "path"');

        // --- keyframes on the timeline: the same request again (loop ticked), with two of the take's
        // own poses pinned (the page has no keyframe editor: the test adds them to the POST body on its
        // way out).
        const keyFrames = [20, 50];
        const keyPoses  = await page.evaluate(
            (frames) => frames.map((f) => ({frame: f, joints: window.pfViewer.take.motion.joints[f]})),
            keyFrames);
        await page.route('**/v1/generate', (route) => {
            const body = JSON.parse(route.request().postData());
            route.continue({postData: JSON.stringify({...body, keyframes: keyPoses})});
        });
        await page.check('#loop');  // a seamless loop stays put: with a path the page must not ask for one
        await page.click('#generate');
        await until(
            page, 'Generate with keyframes answers',
            () => document.querySelector('#timeline .keyframe') ||
                document.getElementById('status').classList.contains('error'),
            null, 60000);
        const ticks = await page.evaluate(
            () => [...document.querySelectorAll('#timeline .keyframe')].map((e) => Number(e.dataset.frame)));
        const listed = await page.evaluate(() => window.pfViewer.take.motion.provenance.request.keyframes);
        log(`keyframes: the answer lists ${JSON.stringify(listed)}; ticks on the timeline at ${
            JSON.stringify(ticks)}`);
        expect(
            JSON.stringify(ticks) === JSON.stringify(keyFrames),
            `the timeline marks keyframes at ${JSON.stringify(ticks)}, ` +
                `expected ${JSON.stringify(keyFrames)}`);
        await page.unroute('**/v1/generate');
        expect(
            sent.length === 2 && sent[1].path && !('loop' in sent[1]),
            `with loop ticked and a path the page sent ${JSON.stringify({...sent[1], prompts: undefined})}`);

        // The screenshot (docs/figures/viewer_path.png): half-way through this take, path and ticks shown.
        await until(
            page, 'the take with keyframes plays to half-way',
            () => Number(document.getElementById('stage').dataset.frame) >=
                Number(document.getElementById('stage').dataset.frames) / 2,
            null, 30000);
        const shot = path.join(args.out, 'viewer_path.png');
        await page.screenshot({path: shot});
        if (args.screenshot) fs.copyFileSync(shot, args.screenshot);
        log(`screenshot ${shot}${args.screenshot ? ` and ${args.screenshot}` : ''}`);

        // --- Clear path: gone from the floor ---------------------------------------------------------
        await page.click('#clear-path');
        const cleared = await page.evaluate(
            () => ({n: window.pfViewer.path.length, shown: !!window.pfViewer.view.drawnPath}));
        expect(
            cleared.n === 0 && !cleared.shown,
            `Clear path left ${cleared.n} point(s), ${cleared.shown ? 'still' : 'not'} drawn`);
        expect(pageErrors.length === 0, `the page reported errors:\n  ${pageErrors.join('\n  ')}`);
        log('ok');
    } catch (error) {
        // What the page showed and said when it failed.
        if (page) await page.screenshot({path: path.join(args.out, 'failure.png')}).catch(() => {});
        if (pageErrors.length) console.error(`the page reported:\n  ${pageErrors.join('\n  ')}`);
        if (page) console.error(`failure screenshot: ${path.join(args.out, 'failure.png')}`);
        throw error;
    } finally {
        await browser?.close().catch(() => {});
        await stopServer(server);
        process.off('exit', onExit);
    }
}

await runTest('path_test', {watchdogS: 150, signals: true, serveLog: true},
              (argv) => parseServerTestArgs(argv, 'PF_VIEWER_PATH_SCREENSHOT'), run);
