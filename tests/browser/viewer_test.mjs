#!/usr/bin/env node
// The viewer end to end (issue 20): starts `phasefusion serve --port 0`, drives the page in Debian's
// headless Chromium through playwright-core (web/node_modules), and checks what a user would see:
// a two-prompt take generates, the skeleton moves (canvas pixels differ between two instants and
// between two scrubbed frames, and agree for the same frame twice), the join is marked, the BVH
// downloads and parses with the take's frame count, and live mode plays a stream that goes on into
// a prompt added while it plays. Fails (never skips) when Chromium or web/node_modules is missing.
//
//   node tests/browser/viewer_test.mjs --binary build/phasefusion --out build/tests/browser
//       [--screenshot docs/viewer.png] [--url http://127.0.0.1:PORT (a server already running)]
//       [--web-dir DIR (serve's --web-dir; default: web/ beside the binary, where the build puts it)]
// PF_VIEWER_SCREENSHOT=PATH does what --screenshot does. Without either, the screenshot goes to
// OUT/viewer.png only: the test never writes into the source tree unless asked.
import fs from 'node:fs';
import path from 'node:path';

import {
    expect, loadPlaywright, makeLog, parseServerTestArgs, runTest, startServer, stopServer, until, waitForHealth
} from './browser_harness.mjs';

const log = makeLog('viewer_test');

// Pixel checks run in the page (copying a 1200 x 700 canvas out through the protocol takes seconds).
// snapshot(name) keeps the WebGL canvas's pixels (the renderer keeps its drawing buffer) under a name.
async function snapshot(page, name) {
    await page.evaluate((key) => {
        const gl = document.querySelector('#view canvas');
        const c  = Object.assign(document.createElement('canvas'), {width: gl.width, height: gl.height});
        const g  = c.getContext('2d');
        g.drawImage(gl, 0, 0);
        (window.__snapshots ??= {})[key] = g.getImageData(0, 0, c.width, c.height);
    }, name);
}

// Fraction of pixels whose colour differs by more than 24 (of 255) in a channel between two snapshots.
function differingFraction(page, a, b) {
    return page.evaluate(([ka, kb]) => {
        const [x, y] = [window.__snapshots[ka], window.__snapshots[kb]];
        if (x.width !== y.width || x.height !== y.height) return 1;
        let differ = 0;
        for (let i = 0; i < x.data.length; i += 4) {
            if (Math.abs(x.data[i] - y.data[i]) > 24 || Math.abs(x.data[i + 1] - y.data[i + 1]) > 24 ||
                Math.abs(x.data[i + 2] - y.data[i + 2]) > 24) {
                differ++;
            }
        }
        return differ / (x.width * x.height);
    }, [a, b]);
}

// Pixels of the figure's limb colours in a snapshot: left blue (0x4f9dff) and right red (0xff5a52), shaded.
function limbPixels(page, name) {
    return page.evaluate((key) => {
        const d  = window.__snapshots[key].data;
        let blue = 0;
        let red  = 0;
        for (let i = 0; i < d.length; i += 4) {
            if (d[i + 2] > 120 && d[i + 2] > d[i] + 60 && d[i + 2] > d[i + 1] + 20) blue++;
            if (d[i] > 120 && d[i] > d[i + 1] + 60 && d[i] > d[i + 2] + 40) red++;
        }
        return {blue, red};
    }, name);
}

// A BVH: the joint names, the channel count, and the motion as numbers per frame.
function parseBvh(text) {
    const lines    = text.split(/\r?\n/);
    const motionAt = lines.findIndex((l) => l.trim() === 'MOTION');
    expect(lines[0].trim() === 'HIERARCHY' && motionAt > 0, 'the BVH has no HIERARCHY ... MOTION sections');
    const joints     = [];
    let channels     = 0;
    let rootChannels = null;
    for (const line of lines.slice(1, motionAt)) {
        const words = line.trim().split(/\s+/);
        if (words[0] === 'ROOT' || words[0] === 'JOINT') joints.push(words[1]);
        if (words[0] === 'CHANNELS') {
            const n = Number(words[1]);
            expect(Number.isInteger(n) && words.length === n + 2, `bad CHANNELS line "${line.trim()}"`);
            if (rootChannels === null) rootChannels = words.slice(2);
            channels += n;
        }
    }
    const frames    = Number((lines[motionAt + 1].match(/^Frames:\s*(\d+)/) || [])[1]);
    const frameTime = Number((lines[motionAt + 2].match(/^Frame Time:\s*([0-9.eE+-]+)/) || [])[1]);
    expect(Number.isInteger(frames) && frames > 0, `bad "Frames:" line "${lines[motionAt + 1]}"`);
    expect(frameTime > 0, `bad "Frame Time:" line "${lines[motionAt + 2]}"`);
    const motion = lines.slice(motionAt + 3).filter((l) => l.trim()).map((l, i) => {
        const values = l.trim().split(/\s+/).map(Number);
        expect(
            values.length === channels && values.every(Number.isFinite),
            `BVH frame ${i}: ${values.length} finite numbers expected ${channels}`);
        return values;
    });
    expect(motion.length === frames, `the BVH says ${frames} frames and has ${motion.length}`);
    return {joints, channels, rootChannels, frames, frameTime, motion};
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
        const context =
            await browser.newContext({viewport: {width: 1200, height: 700}, acceptDownloads: true});
        page = await context.newPage();
        page.on('pageerror', (error) => pageErrors.push(`page error: ${error.message}`));
        page.on('console', (m) => m.type() === 'error' && pageErrors.push(`console error: ${m.text()}`));
        log('chromium started');
        await page.goto(`${url}/`);
        await until(
            page, 'the page shows the model from /v1/model',
            () => /^model: \S/.test(document.getElementById('model-info').textContent));
        expect(
            await page.evaluate(() => !!document.querySelector('#view canvas')?.getContext),
            'the page has no 3-D canvas');
        log('page loaded');

        // --- a take: two prompts, Generate -------------------------------------------------------
        await page.fill('#prompt-text', 'a person walks forward');
        await page.fill('#prompt-seconds', '4');
        await page.click('#add-prompt');
        await page.fill('#prompt-text', 'someone waves with the right arm');
        await page.fill('#prompt-seconds', '3');
        await page.click('#generate');  // takes the typed prompt as the second one
        await until(
            page, 'Generate answers and the take plays', () => document.body.dataset.state === 'playing',
            null, 40000);
        const take = await page.evaluate(
            () => ({
                frames: Number(document.getElementById('stage').dataset.frames),
                segments: [...document.querySelectorAll('#timeline .segment')].map((e) => e.textContent),
                joins: [...document.querySelectorAll('#timeline .join')].map((e) => Number(e.dataset.frame)),
                prompts: document.querySelectorAll('#prompt-list li').length,
            }));
        log(`take: ${take.frames} frames, segments ${JSON.stringify(take.segments)}, joins at ${take.joins}`);
        expect(take.prompts === 2, `the prompt list holds ${take.prompts} prompts, expected 2`);
        expect(take.frames === 140, `the take has ${take.frames} frames, expected 140 (4 s + 3 s at 20 fps)`);
        expect(
            JSON.stringify(take.segments) ===
                JSON.stringify(['a person walks forward', 'someone waves with the right arm']),
            `the timeline shows segments ${JSON.stringify(take.segments)}`);
        expect(
            take.joins.length === 1 && take.joins[0] === 80,
            `the join is marked at ${take.joins}, expected frame 80`);

        // --- the skeleton moves: two instants of playback, two scrubbed frames, one frame twice -----
        const frameA = Number(await page.getAttribute('#stage', 'data-frame'));
        await snapshot(page, 'a');
        await page.waitForTimeout(600);
        const frameB = Number(await page.getAttribute('#stage', 'data-frame'));
        await snapshot(page, 'b');
        const playDiff = await differingFraction(page, 'a', 'b');
        const limbs    = await limbPixels(page, 'a');
        log(`playing: frame ${frameA} -> ${frameB}, ${(100 * playDiff).toFixed(2)} % of pixels differ; ` +
            `limb pixels blue ${limbs.blue}, red ${limbs.red}`);
        expect(frameB > frameA, `playback did not advance (frame ${frameA} then ${frameB})`);
        expect(playDiff > 0.001, 'the canvas did not change while the take played');
        expect(
            limbs.blue > 150 && limbs.red > 150,
            `the figure's limbs are hardly on screen (blue ${limbs.blue}, red ${limbs.red} pixels)`);

        // While it plays, in the walk: what docs/viewer.png shows.
        await until(
            page, 'playback reaches frame 40',
            () => Number(document.getElementById('stage').dataset.frame) >= 40);
        const shot = path.join(args.out, 'viewer.png');
        await page.screenshot({path: shot});
        if (args.screenshot) fs.copyFileSync(shot, args.screenshot);
        log(`screenshot ${shot}${args.screenshot ? ` and ${args.screenshot}` : ''}`);

        // Pause (unless a very slow machine has played the whole take by now: then it has stopped).
        if ((await page.textContent('#play')) === 'Pause') await page.click('#play');
        await until(page, 'Pause pauses', () => document.getElementById('play').textContent === 'Play');
        const scrubTo = async (frame, name) => {
            await page.locator('#scrub').evaluate((e, f) => {
                e.value = String(f);
                e.dispatchEvent(new Event('input', {bubbles: true}));
            }, frame);
            // A seek draws at once, the camera put straight on the root (no easing).
            await until(
                page, `scrub to frame ${frame}`,
                (f) => document.getElementById('stage').dataset.frame === String(f), frame);
            await snapshot(page, name);
        };
        await scrubTo(10, 's10');
        await scrubTo(60, 's60');
        await scrubTo(10, 's10again');
        const scrubDiff = await differingFraction(page, 's10', 's60');
        const sameDiff  = await differingFraction(page, 's10', 's10again');
        log(`scrub: frames 10 vs 60 differ in ${(100 * scrubDiff).toFixed(2)} %, ` +
            `10 vs 10 in ${(100 * sameDiff).toFixed(3)} % of pixels`);
        expect(scrubDiff > 0.001, 'frames 10 and 60 of the take look the same');
        expect(sameDiff < 0.0005, 'the same frame drawn twice looks different');

        // --- downloads ---------------------------------------------------------------------------
        const [bvhDownload] =
            await Promise.all([page.waitForEvent('download', {timeout: 40000}), page.click('#download-bvh')]);
        const bvhPath = path.join(args.out, 'viewer_take.bvh');
        await bvhDownload.saveAs(bvhPath);
        const bvh    = parseBvh(fs.readFileSync(bvhPath, 'utf8'));
        const xs     = bvh.motion.map((f) => f[bvh.rootChannels.indexOf('Xposition')]);
        const zs     = bvh.motion.map((f) => f[bvh.rootChannels.indexOf('Zposition')]);
        const travel = Math.hypot(xs.at(-1) - xs[0], zs.at(-1) - zs[0]);
        log(`BVH ${bvhDownload.suggestedFilename()}: ${bvh.joints.length} joints, ${
                bvh.channels} channels, ` +
            `${bvh.frames} frames of ${bvh.frameTime} s, root travels ${travel.toFixed(1)} cm`);
        expect(
            bvh.joints.length === 22 && bvh.joints.includes('pelvis') && bvh.joints.includes('head'),
            `the BVH has joints ${bvh.joints}, expected the 22 SMPL joints`);
        expect(bvh.frames === take.frames, `the BVH has ${bvh.frames} frames, the take ${take.frames}`);
        expect(
            Math.abs(bvh.frameTime - 0.05) < 1e-6,
            `the BVH frame time is ${bvh.frameTime}, expected 0.05 (20 fps)`);
        expect(travel > 30, `the walk's root moves ${travel.toFixed(1)} cm, expected more than 30`);

        const [jsonDownload] =
            await Promise.all([page.waitForEvent('download'), page.click('#download-json')]);
        const jsonPath = path.join(args.out, 'viewer_take.json');
        await jsonDownload.saveAs(jsonPath);
        const motion = JSON.parse(fs.readFileSync(jsonPath, 'utf8'));
        expect(
            motion.format === 'phasefusion-motion' && motion.n_frames === take.frames &&
                motion.joints.length === take.frames,
            'the downloaded JSON is not the take in the phasefusion-motion format');
        log(`JSON ${jsonDownload.suggestedFilename()}: ${motion.n_frames} frames`);

        // --- live: a stream, then a prompt added while it plays -------------------------------------
        while (await page.locator('#prompt-list .remove').count())
            await page.locator('#prompt-list .remove').first().click();
        await page.fill('#prompt-text', 'a person walks forward');
        await page.click('#live');
        await until(
            page, 'the live stream plays 20 frames',
            () => Number(document.getElementById('stage').dataset.received) >= 20, null, 40000);
        await snapshot(page, 'liveA');
        const framesA = Number(await page.getAttribute('#stage', 'data-received'));
        await page.fill('#prompt-text', 'a person jumps');
        await page.click('#add-prompt');
        await until(
            page, 'the status names the added prompt with its start frame',
            () => /"a person jumps" from frame \d+/.test(document.getElementById('status').textContent));
        const joinFrame = Number((await page.locator('#status').textContent()).match(/from frame (\d+)/)[1]);
        log(`live: ${framesA} frames when "a person jumps" was added; it starts at frame ${joinFrame}`);
        expect(
            joinFrame >= framesA,
            `the new prompt starts at frame ${joinFrame}, before the ${framesA} frames already sent`);
        // The stream goes on into the new prompt: a second of its frames arrives, under its own segment.
        await until(
            page, 'the stream plays a second of "a person jumps"',
            (f) => Number(document.getElementById('stage').dataset.received) >= f + 20 &&
                [...document.querySelectorAll('#timeline .segment')].some(
                    (e) => e.textContent === 'a person jumps'),
            joinFrame, 30000);
        const live =
            await page.evaluate(() => ({
                                    frames: Number(document.getElementById('stage').dataset.received),
                                    segments: [...document.querySelectorAll('#timeline .segment')].map(
                                        (e) => ({text: e.textContent, start: Number(e.dataset.start)})),
                                    joins: document.querySelectorAll('#timeline .join').length,
                                }));
        const jumps = live.segments.find((s) => s.text === 'a person jumps');
        await snapshot(page, 'liveB');
        await page.screenshot({path: path.join(args.out, 'viewer_live.png')});
        const liveDiff = await differingFraction(page, 'liveA', 'liveB');
        log(`live: ${live.frames} frames, segments ${JSON.stringify(live.segments)}, ${
                live.joins} join(s) marked; ` +
            `${(100 * liveDiff).toFixed(2)} % of pixels changed`);
        expect(
            jumps.start === joinFrame,
            `"a person jumps" starts at frame ${jumps.start} on the timeline, the server said ${joinFrame}`);
        expect(live.joins >= 1, 'no join is marked on the live timeline');
        expect(liveDiff > 0.001, 'the canvas did not change while the stream played');
        await page.click('#live');  // stop
        await until(page, 'Stop live stops', () => document.body.dataset.state === 'stopped');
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

await runTest('viewer_test', {watchdogS: 150, signals: true, serveLog: true},
              (argv) => parseServerTestArgs(argv, 'PF_VIEWER_SCREENSHOT'), run);
