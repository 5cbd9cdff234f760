#!/usr/bin/env node
// The viewer's static mode end to end (issue 32): serves build/web from a plain static file server
// inside this process (no phasefusion process runs), opens the page in Debian's headless Chromium
// through playwright-core, and checks that window.phasefusion.generate(request), with request the
// body of POST /v1/generate, answers the same motion JSON as the native CLI for the same request
// (joints within 1e-4 m), on the SIMD build and on the fallback without SIMD (?wasm=nosimd), and the
// same for a walk along a top-level "path" (the CLI's --path FILE.json), whose root must end within
// 0.05 m of the path's last point; then that the page's own Generate button plays a take in static mode. Prints, never asserts, the timings:
// time to the first motion after the page starts loading, and per 10 s motion in each build.
// Fails (never skips) when Chromium, web/node_modules or the WebAssembly build is missing.
//
//   node tests/browser/static_test.mjs --binary build/phasefusion --out build/tests/browser/static
//       [--web-dir build/web (default: web/ beside the binary)] [--screenshot docs/figures/x.png]
//       [--runs N (timed 10 s motions per build, default 5)]
//       [--url http://127.0.0.1:PORT (a static server already serving the web dir, e.g.
//        `python3 -m http.server -d build/web PORT`, instead of the test's own)]
// PF_STATIC_SCREENSHOT=PATH does what --screenshot does.
import {spawnSync} from 'node:child_process';
import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';

import {expect, loadPlaywright, makeLog, runTest} from './browser_harness.mjs';

// The take the test compares: two prompts, the README's walk then a jump.
const kRequest = {
    prompts: [{text: 'a person walks forward', seconds: 5}, {text: 'a person jumps', seconds: 3}],
    seed: 1
};
const kTolerance  = 1e-4;  // metres
// A walk along a path (the top-level "path" of POST /v1/generate, the CLI's --path FILE.json): the
// same seed, no length given (the path's own), its root ending on the path's last point.
const kPath        = {points: [[0, 0], [0, 3], [3, 3]]};
const kPathRequest = {prompts: [{text: 'a person walks forward'}], seed: 1, path: kPath};
const kPathEndTolerance = 0.05;  // metres, the root's last frame from the path's last point (x, z)
const kTenSeconds = {
    prompts: [{text: 'a person walks forward', seconds: 10}],
    seed: 1
};

function parseArgs(argv) {
    const args = {
        binary: null,
        out: null,
        'web-dir': null,
        url: null,
        screenshot: process.env.PF_STATIC_SCREENSHOT || null,
        runs: '5',
        chromium: process.env.PF_CHROMIUM || '/usr/bin/chromium'
    };
    for (let i = 0; i < argv.length; i += 2) {
        const key = argv[i].replace(/^--/, '');
        if (!(key in args) || argv[i + 1] === undefined)
            throw new Error(`unknown or incomplete option ${argv[i]}`);
        args[key] = argv[i + 1];
    }
    if (!args.binary) throw new Error('give --binary PATH/phasefusion (the native reference)');
    if (!args.out) throw new Error('give --out DIR (the reference motion and the screenshot go there)');
    args['web-dir'] ??= path.join(path.dirname(args.binary), 'web');
    args.runs       = Number(args.runs);
    return args;
}

const log = makeLog('static_test');

// Any static file server does; this one is a few lines of node, so that the test needs nothing else.
// application/wasm matters: without it browsers refuse streaming compilation (and fall back).
const kTypes = {
    '.html': 'text/html; charset=utf-8',
    '.js': 'text/javascript; charset=utf-8',
    '.css': 'text/css; charset=utf-8',
    '.wasm': 'application/wasm',
    '.json': 'application/json',
};
function startStaticServer(root) {
    const served  = [];
    const missing = [];
    const server  = http.createServer((req, res) => {
         const url = new URL(req.url, 'http://localhost');
         let file  = path.normalize(path.join(root, decodeURIComponent(url.pathname)));
         const ok  = file.startsWith(root) && fs.existsSync(file);
         if (ok && fs.statSync(file).isDirectory()) file = path.join(file, 'index.html');
        if (!ok || !fs.existsSync(file)) {
             missing.push(url.pathname);
             res.writeHead(404, {'Content-Type': 'text/plain'});
             res.end('not found');
             return;
        }
         const bytes = fs.readFileSync(file);
         served.push({path: url.pathname, bytes: bytes.length});
         res.writeHead(200, {
             'Content-Type': kTypes[path.extname(file)] || 'application/octet-stream',
             'Content-Length': bytes.length
         });
         res.end(bytes);
     });
    return new Promise(
        (resolve) => server.listen(
            0, '127.0.0.1',
            () => resolve({server, served, missing, url: `http://127.0.0.1:${server.address().port}`})));
}

// Runs `binary generate ...argv -o FILE` and returns FILE's text.
function generateNatively(binary, argv, file) {
    const all = ['generate', ...argv, '-o', file];
    const run = spawnSync(binary, all, {encoding: 'utf8'});
    expect(run.status === 0, `${binary} ${all.join(' ')} failed (${run.status}): ${run.stderr}`);
    return fs.readFileSync(file, 'utf8');
}

// The native CLI's answer for kRequest: the same prompts, seconds and seed as flags.
function nativeMotion(binary, out) {
    const read = (ext) => {
        const argv = [kRequest.prompts[0].text, '--seconds', String(kRequest.prompts[0].seconds)];
        for (const p of kRequest.prompts.slice(1))
            argv.push('--then', p.text, '--seconds', String(p.seconds));
        argv.push('--seed', String(kRequest.seed));
        return generateNatively(binary, argv, path.join(out, `native.${ext}`));
    };
    return {motion: JSON.parse(read('json')), bvh: read('bvh')};
}

// The native CLI's answer for kPathRequest: the path in a file, `--path FILE.json`.
function nativePathMotion(binary, out) {
    const file = path.join(out, 'path.json');
    fs.writeFileSync(file, JSON.stringify(kPath));
    const argv = [kPathRequest.prompts[0].text, '--seed', String(kPathRequest.seed), '--path', file];
    return JSON.parse(generateNatively(binary, argv, path.join(out, 'native_path.json')));
}

// The largest difference between the numbers of two BVH texts that have the same words otherwise
// (the browser's floats differ from the native ones in the last bits; its "%.*f" must not).
function maxBvhDifference(a, b) {
    const wa = a.split(/\s+/), wb = b.split(/\s+/);
    expect(wa.length === wb.length, `the BVH has ${wa.length} words in the browser, ${wb.length} natively`);
    let worst = 0;
    wa.forEach((w, i) => {
        const x = Number(w), y = Number(wb[i]);
        if (Number.isNaN(x) || Number.isNaN(y))
            expect(w === wb[i], `BVH word ${i}: "${w}" in the browser, "${wb[i]}" natively`);
        else
            worst = Math.max(worst, Math.abs(x - y));
    });
    return worst;
}

function maxJointDifference(a, b) {
    expect(a.length === b.length, `${a.length} frames in the browser, ${b.length} natively`);
    let worst = {d: 0, frame: 0, joint: 0};
    a.forEach((frame, t) => frame.forEach((joint, j) => joint.forEach((v, k) => {
        const d = Math.abs(v - b[t][j][k]);
        if (!(d <= worst.d)) worst = {d, frame: t, joint: j};  // NaN counts as the worst
    })));
    return worst;
}

function median(values) {
    const s = [...values].sort((x, y) => x - y);
    return s[Math.floor(s.length / 2)];
}

// Opens the page (optionally ?wasm=VARIANT), calls window.phasefusion.generate as soon as it
// exists, and returns the motion, the page-clock times and `runs` timed 10 s motions.
async function openAndGenerate(context, url, query, runs, pageError) {
    const page   = await context.newPage();
    const errors = [];
    page.on('pageerror', (error) => errors.push(`page error: ${error.message}`));
    page.on(
        'console',
        (m) => m.type() === 'error' && pageError(m.text()) && errors.push(`console error: ${m.text()}`));
    await page.goto(`${url}/${query}`);
    const first = await page.evaluate(async (request) => {
        while (!window.phasefusion) await new Promise((r) => setTimeout(r, 5));
        const motion = await window.phasefusion.generate(request);
        // performance.now() counts from the navigation's start: the first motion after page load.
        const at            = performance.now();
        const {mode, model} = await window.phasefusion.ready;
        return {
            motion,
            first_motion_ms: at,
            first_generate_ms: window.phasefusion.lastGenerateMs,
            mode,
            model,
            ready_mode: window.phasefusion.mode
        };
    }, kRequest);
    // A bad body is refused as the server refuses it: its code and a message naming the field.
    const refused = await page.evaluate(async () => {
        try {
            await window.phasefusion.generate({prompts: [{text: 'a person walks', seconds: -1}]});
            return null;
        } catch (error) {
            return {code: error.code, message: error.message};
        }
    });
    expect(
        refused && refused.code === 'bad_request' && /prompts\[0\]\.seconds/.test(refused.message),
        `a negative length was not refused as bad_request naming prompts[0].seconds: ${
            JSON.stringify(refused)}`);
    const times = await page.evaluate(async ([request, n]) => {
        const ms = [];
        for (let i = 0; i < n + 2; ++i) {  // two warm-up motions: the engine's optimising tier
            const t0     = performance.now();
            const motion = await window.phasefusion.generate(request);
            if (i >= 2) ms.push(performance.now() - t0);
            if (motion.n_frames !== 200) throw new Error(`a 10 s motion of ${motion.n_frames} frames`);
        }
        return ms;
    }, [kTenSeconds, runs]);
    return {page, errors, ...first, times};
}

async function run(args) {
    expect(
        fs.existsSync(args.chromium),
        `${args.chromium} is missing: install Debian's chromium (scripts/install-deps.sh does), or set PF_CHROMIUM`);
    const web = path.resolve(args['web-dir']);
    for (const f
             of ['index.html', 'wasm/phasefusion-simd.wasm', 'wasm/phasefusion-nosimd.wasm',
                 'models/phasefusion-default.pfb'])
        expect(
            fs.existsSync(path.join(web, f)), `${web}/${f} is missing: build the browser build (make wasm)`);
    const {chromium} = loadPlaywright();
    fs.mkdirSync(args.out, {recursive: true});

    const {motion: native, bvh: nativeBvh} = nativeMotion(args.binary, args.out);
    log(`native reference: ${native.n_frames} frames`);
    const nativePath = nativePathMotion(args.binary, args.out);
    log(`native reference along the path: ${nativePath.n_frames} frames`);
    const own                       = await startStaticServer(web);
    const {server, served, missing} = own;
    const url                       = args.url ? args.url.replace(/\/$/, '') : own.url;
    // The page asks GET v1/model once to find out whether a server is behind it: the one 404 that
    // static mode expects (Chromium logs it as a console error, filtered out below).
    const pageError = (text) => !(text.includes('status of 404') && missing.every((p) => p === '/v1/model'));
    log(`static server at ${url} for ${web}`);
    let browser = null;
    try {
        browser       = await chromium.launch({
                  executablePath: args.chromium,
                  headless: true,
                  args: [
                '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
                '--ignore-gpu-blocklist'
                  ],
              });
        const context = await browser.newContext({viewport: {width: 1200, height: 700}});
        for (const variant of ['simd', 'nosimd']) {
            served.length = 0;
            const r       = await openAndGenerate(
                      context, url, variant === 'simd' ? '' : '?wasm=nosimd', args.runs, pageError);
            expect(
                r.mode === 'static' && r.ready_mode === 'static',
                `the page runs in mode ${r.mode}, not static`);
            expect(
                r.model.variant === variant,
                `the page loaded the ${r.model.variant} build, expected ${variant}`);
            expect(
                r.motion.format === 'phasefusion-motion' && Array.isArray(r.motion.joints),
                'generate() did not answer the motion JSON');
            expect(
                r.motion.n_frames === native.n_frames,
                `${r.motion.n_frames} frames in the browser, ${native.n_frames} natively`);
            expect(
                JSON.stringify(r.motion.segments.map((s) => [s.text, s.start_frame, s.end_frame])) ===
                    JSON.stringify(native.segments.map((s) => [s.text, s.start_frame, s.end_frame])),
                'the segments differ from the native ones');
            const worst = maxJointDifference(r.motion.joints, native.joints);
            const t     = r.model.timings;
            const ms = (v) => `${v.toFixed(0)} ms`;
            const file = (f) => `${f} ${fs.statSync(path.join(web, f)).size} B`;
            log(`${variant}: joints within ${worst.d.toExponential(2)} m of the native CLI's (frame ${
                worst.frame}, joint ${worst.joint})`);
            log(`${variant}: first motion ${ms(r.first_motion_ms)} after navigation; the worker: created at ${
                ms(t.worker_created_ms)}, module instantiated ${ms(t.instantiate_ms)} and model fetched ${
                ms(t.model_fetch_ms)} after that, model loaded in ${ms(t.load_ms)}, first motion made in ${
                ms(r.first_generate_ms)}`);
            log(`${variant}: 10 s motion: median ${median(r.times).toFixed(1)} ms of ${r.times.length} [${
                r.times.map((v) => v.toFixed(1)).join(', ')}]`);
            log(`${variant}: downloads ${file(`wasm/phasefusion-${variant}.wasm`)}, ${
                file(`wasm/phasefusion-${variant}.js`)}, ${file('models/phasefusion-default.pfb')}`);
            expect(
                worst.d <= kTolerance,
                `the browser's joints differ from the native CLI's by ${worst.d} m ` +
                    `(frame ${worst.frame}, joint ${worst.joint}; tolerance ${kTolerance})`);
            expect(
                !served.some((s) => s.path.startsWith('/v1/') && s.path !== '/v1/model'),
                'the page asked the (absent) server to generate');
            expect(r.errors.length === 0, `the page reported errors:\n  ${r.errors.join('\n  ')}`);
            // The BVH of the same request: the same text but for the last digits (cm, degrees).
            const bvh =
                await r.page.evaluate((q) => window.phasefusion.generate({...q, format: 'bvh'}), kRequest);
            const bvhDiff = maxBvhDifference(bvh, nativeBvh);
            log(`${variant}: the BVH's numbers within ${bvhDiff.toExponential(2)} of the native CLI's`);
            expect(bvhDiff <= 0.01, `the browser's BVH differs from the native one by ${bvhDiff}`);
            // A walk along a path: the same take as the CLI's --path, its root ending on the last point.
            const along = await r.page.evaluate(async (q) => {
                try {
                    return {motion: await window.phasefusion.generate(q)};
                } catch (error) {
                    return {code: error.code, message: error.message};
                }
            }, kPathRequest);
            expect(
                along.motion,
                `static mode refused the path take: ${along.code}: ${along.message}`);
            expect(
                along.motion.n_frames === nativePath.n_frames &&
                    along.motion.joints.length === nativePath.joints.length,
                `the path take has ${along.motion.n_frames} frames in the browser, ${
                    nativePath.n_frames} natively`);
            const pathWorst = maxJointDifference(along.motion.joints, nativePath.joints);
            const root      = along.motion.joints[along.motion.joints.length - 1][0];
            const goal      = kPath.points[kPath.points.length - 1];
            const miss      = Math.hypot(root[0] - goal[0], root[2] - goal[1]);
            log(`${variant}: path take: ${along.motion.n_frames} frames, joints within ${
                pathWorst.d.toExponential(2)} m of the native CLI's (frame ${pathWorst.frame}, joint ${
                pathWorst.joint}); the root ends ${miss.toFixed(3)} m from [${goal}]`);
            expect(
                pathWorst.d <= kTolerance,
                `the path take's joints differ from the native CLI's by ${pathWorst.d} m ` +
                    `(frame ${pathWorst.frame}, joint ${pathWorst.joint}; tolerance ${kTolerance})`);
            expect(
                miss <= kPathEndTolerance,
                `the path take's root ends at [${root[0]}, ${root[2]}], ${miss} m from [${goal}] (limit ${
                    kPathEndTolerance})`);
            await r.page.close();
        }

        // The page itself in static mode: prompts, Generate, the take plays.
        const page   = await context.newPage();
        const errors = [];
        page.on('pageerror', (error) => errors.push(`page error: ${error.message}`));
        page.on(
            'console',
            (m) => m.type() === 'error' && pageError(m.text()) && errors.push(`console error: ${m.text()}`));
        await page.goto(`${url}/`);
        await page.waitForFunction(() => document.body.dataset.mode === 'static', null, {timeout: 30000});
        for (const p of kRequest.prompts) {
            await page.fill('#prompt-text', p.text);
            await page.fill('#prompt-seconds', String(p.seconds));
            await page.click('#add-prompt');
        }
        await page.click('#generate');
        await page.waitForFunction(() => document.body.dataset.state === 'playing', null, {timeout: 30000});
        expect(
            Number(await page.getAttribute('#stage', 'data-frames')) === native.n_frames,
            'the page plays a take of another length');
        expect(await page.isDisabled('#live'), 'Live is offered in static mode, which has no streams');
        await page.waitForFunction(
            () => Number(document.getElementById('stage').dataset.frame) >= 40, null, {timeout: 20000});
        const shot = path.join(args.out, 'static.png');
        await page.screenshot({path: shot});
        if (args.screenshot) fs.copyFileSync(shot, args.screenshot);
        log(`page: "${await page.textContent('#model-info')}", status "${
                await page.textContent('#status')}"; ` +
            `screenshot ${shot}${args.screenshot ? ` and ${args.screenshot}` : ''}`);
        expect(errors.length === 0, `the page reported errors:\n  ${errors.join('\n  ')}`);
        log('ok');
    } finally {
        await browser?.close().catch(() => {});
        server.close();
    }
}

// Ends itself before ctest's TIMEOUT (240 s) would kill it.
await runTest('static_test', {watchdogS: 200}, parseArgs, run);
