// The 3-D view: a stick figure of the motion's skeleton (thin cylinders between each joint and its
// parent, a sphere per joint), a ground grid, the root's path on the ground, a path drawn on the
// floor to generate along (docs/viewer.md), and a camera that follows the root; a drag orbits it,
// the wheel zooms. Positions are metres, Y up, as in the `.json` motion format (docs/formats.md).
import * as THREE from 'three';

const LEFT         = 0x4f9dff;  // left limbs blue, right red: the same convention as `phasefusion render`
const RIGHT        = 0xff5a52;
const CENTRE       = 0xd9dde3;
const BONE_RADIUS  = 0.022;
const JOINT_RADIUS = 0.035;
const GRID_CELL    = 0.5;  // metres
const GRID_SIZE    = 20;
// The camera looks at the root from the front-left, more from the side than the front (the legs
// show their swing), a little above the head.
const CAMERA_OFFSET = new THREE.Vector3(3.5, 1.5, 2.3);
const LOOK_HEIGHT   = 0.85;
// A pointer that moves more than this (CSS pixels) between press and release drags the camera;
// less is a click (on the floor: a path point).
const DRAG_PIXELS = 5;
const PATH_COLOUR = 0xffb347;  // the path to follow: the timeline's join colour; the root's own is blue
const PATH_WIDTH  = 0.05;      // metres, a flat ribbon: WebGL draws lines one pixel wide
const PATH_MARKER = 0.07;      // radius of a point's disc; the first point's is larger

function sideColour(name) {
    if (/^(L_|left)/i.test(name)) return LEFT;
    if (/^(R_|right)/i.test(name)) return RIGHT;
    return CENTRE;
}

// A GRID_SIZE x GRID_SIZE metre grid of GRID_CELL cells, brighter every metre, centred on the
// origin. Made of one short segment per cell edge rather than a few long lines: a long line that
// passes behind the camera is dropped whole by some rasterisers (SwiftShader, the headless test's).
function groundGrid() {
    const half      = GRID_SIZE / 2;
    const n         = Math.round(GRID_SIZE / GRID_CELL);
    const minor     = new THREE.Color(0x2c333c);
    const major     = new THREE.Color(0x48515c);
    const positions = [];
    const colours   = [];
    for (let i = 0; i <= n; i++) {
        const u      = -half + i * GRID_CELL;
        const colour = Math.abs(u - Math.round(u)) < 1e-6 ? major : minor;
        for (let k = 0; k < n; k++) {
            const v0 = -half + k * GRID_CELL;
            const v1 = v0 + GRID_CELL;
            positions.push(u, 0, v0, u, 0, v1, v0, 0, u, v1, 0, u);
            for (let c = 0; c < 4; c++) colours.push(colour.r, colour.g, colour.b);
        }
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
    geometry.setAttribute('color', new THREE.Float32BufferAttribute(colours, 3));
    return new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({vertexColors: true}));
}

export class SkeletonView {
    constructor(container) {
        this.container = container;
        // preserveDrawingBuffer keeps the last frame readable (screenshots, the browser test).
        this.renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
        this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
        container.appendChild(this.renderer.domElement);

        this.scene            = new THREE.Scene();
        this.scene.background = new THREE.Color(0x15181d);
        this.scene.fog        = new THREE.Fog(0x15181d, 6, GRID_SIZE / 2);
        this.camera           = new THREE.PerspectiveCamera(45, 1, 0.05, 100);
        this.scene.add(new THREE.HemisphereLight(0xffffff, 0x30343a, 2.2));
        const sun = new THREE.DirectionalLight(0xffffff, 1.6);
        sun.position.set(3, 6, 4);
        this.scene.add(sun);

        this.grid = groundGrid();
        this.scene.add(this.grid);
        const floor = new THREE.Mesh(
            new THREE.CircleGeometry(2 * GRID_SIZE, 48), new THREE.MeshBasicMaterial({color: 0x1b1f25}));
        floor.rotation.x = -Math.PI / 2;
        floor.position.y = -0.002;
        this.floor       = floor;
        this.scene.add(floor);

        this.figure = new THREE.Group();
        this.scene.add(this.figure);
        this.path      = null;
        this.drawnPath = null;  // the path to follow (setDrawnPath): a group of ribbon and markers
        this.joints    = [];
        this.bones     = [];
        this.parents   = [];
        this.target    = new THREE.Vector3(0, LOOK_HEIGHT, 0);
        this.hasTarget = false;
        // The camera around the target: CAMERA_OFFSET as yaw, pitch and distance, which a drag turns.
        this.orbit = new THREE.Spherical().setFromVector3(CAMERA_OFFSET);
        this.placeCamera();
        this.onFloorClick = null;  // (x, z) => void: a click (not a drag) that lands on the floor
        this.listenPointer(this.renderer.domElement);

        new ResizeObserver(() => this.resize()).observe(container);
        this.resize();
    }

    // A press and release that stays within DRAG_PIXELS is a click: onFloorClick gets where it
    // meets the floor. A longer move orbits the camera (horizontal: around the root, vertical: up
    // and down) and is never a click.
    listenPointer(canvas) {
        let press = null;
        canvas.addEventListener('pointerdown', (event) => {
            if (event.button !== 0) return;
            const [x, y] = [event.clientX, event.clientY];
            press        = {x, y, lastX: x, lastY: y, drag: false};
            canvas.setPointerCapture(event.pointerId);
        });
        canvas.addEventListener('pointermove', (event) => {
            if (!press) return;
            if (!press.drag && Math.hypot(event.clientX - press.x, event.clientY - press.y) > DRAG_PIXELS)
                press.drag = true;
            if (!press.drag) return;
            this.turn((event.clientX - press.lastX) * -0.008, (event.clientY - press.lastY) * -0.006);
            press.lastX = event.clientX;
            press.lastY = event.clientY;
        });
        const release = (event, cancelled) => {
            if (!press) return;
            const click = !press.drag && !cancelled;
            press       = null;
            if (canvas.hasPointerCapture(event.pointerId)) canvas.releasePointerCapture(event.pointerId);
            if (!click || !this.onFloorClick) return;
            const point = this.floorPoint(event.clientX, event.clientY);
            if (point) this.onFloorClick(point[0], point[1]);
        };
        canvas.addEventListener('pointerup', (event) => release(event, false));
        canvas.addEventListener('pointercancel', (event) => release(event, true));
        canvas.addEventListener('wheel', (event) => {
            event.preventDefault();
            const radius      = this.orbit.radius * Math.exp(event.deltaY * 0.001);
            this.orbit.radius = Math.min(25, Math.max(1.2, radius));
            this.placeCamera();
            this.render();
        }, {passive: false});
    }

    // Turns the camera around the target by dYaw and dPitch (radians), the pitch kept above the floor.
    turn(dYaw, dPitch) {
        this.orbit.theta += dYaw;
        this.orbit.phi = Math.min(Math.PI / 2 - 0.05, Math.max(0.08, this.orbit.phi + dPitch));
        this.placeCamera();
        this.render();
    }

    // [x, z] where the ray through a point of the page (client pixels) meets the floor (y = 0), or
    // null when it misses (above the horizon).
    floorPoint(clientX, clientY) {
        const box = this.renderer.domElement.getBoundingClientRect();
        const ndc = new THREE.Vector2(
            ((clientX - box.left) / box.width) * 2 - 1, -((clientY - box.top) / box.height) * 2 + 1);
        const ray = new THREE.Raycaster();
        ray.setFromCamera(ndc, this.camera);
        const floor = new THREE.Plane(new THREE.Vector3(0, 1, 0), 0);
        const hit   = ray.ray.intersectPlane(floor, new THREE.Vector3());
        return hit ? [hit.x, hit.z] : null;
    }

    // The page point (client pixels) where a world point [x, y, z] is drawn, and whether it is in view.
    screenPoint([x, y, z]) {
        const box = this.renderer.domElement.getBoundingClientRect();
        const p   = new THREE.Vector3(x, y, z).project(this.camera);
        return {
            x: box.left + ((p.x + 1) / 2) * box.width,
            y: box.top + ((1 - p.y) / 2) * box.height,
            visible: p.z > -1 && p.z < 1 && Math.abs(p.x) <= 1 && Math.abs(p.y) <= 1
        };
    }

    // The path to follow, [[x, z], ...] on the floor (or null / [] to drop it): a ribbon through the
    // points, a disc on each, the first one larger (where the take starts).
    setDrawnPath(points) {
        if (this.drawnPath) {
            this.scene.remove(this.drawnPath);
            this.drawnPath.traverse((o) => o.geometry?.dispose());
            this.drawnPath = null;
        }
        if (!points || !points.length) {
            this.render();
            return;
        }
        const material = new THREE.MeshBasicMaterial({color: PATH_COLOUR, side: THREE.DoubleSide});
        const group    = new THREE.Group();
        const y        = 0.006;  // above the grid, under the root's own track (0.009)
        const ribbon   = [];
        for (let i = 1; i < points.length; i++) {
            const [x0, z0] = points[i - 1];
            const [x1, z1] = points[i];
            const length   = Math.hypot(x1 - x0, z1 - z0);
            if (length < 1e-6) continue;
            const nx = (-(z1 - z0) / length) * (PATH_WIDTH / 2);  // the side, across the segment
            const nz = ((x1 - x0) / length) * (PATH_WIDTH / 2);
            ribbon.push(x0 + nx, y, z0 + nz, x0 - nx, y, z0 - nz, x1 + nx, y, z1 + nz);
            ribbon.push(x1 + nx, y, z1 + nz, x0 - nx, y, z0 - nz, x1 - nx, y, z1 - nz);
        }
        if (ribbon.length) {
            const geometry = new THREE.BufferGeometry();
            geometry.setAttribute('position', new THREE.Float32BufferAttribute(ribbon, 3));
            group.add(new THREE.Mesh(geometry, material));
        }
        points.forEach(([x, z], i) => {
            const radius    = i === 0 ? 1.6 * PATH_MARKER : PATH_MARKER;
            const disc      = new THREE.Mesh(new THREE.CircleGeometry(radius, 20), material);
            disc.rotation.x = -Math.PI / 2;
            disc.position.set(x, y + 0.001, z);
            group.add(disc);
        });
        this.drawnPath = group;
        this.scene.add(group);
        this.render();
    }

    // Builds the figure for a skeleton: {joints: [names], parents: [ints]}.
    setSkeleton(skeleton) {
        this.figure.clear();
        this.joints  = [];
        this.bones   = [];
        this.parents = skeleton.parents;
        const sphere = new THREE.SphereGeometry(JOINT_RADIUS, 14, 10);
        // A unit cylinder along +Y from 0 to 1: each frame it is stretched and turned onto a bone.
        const cylinder = new THREE.CylinderGeometry(BONE_RADIUS, BONE_RADIUS, 1, 10, 1);
        cylinder.translate(0, 0.5, 0);
        const materials = new Map();
        const material = (colour) => {
            if (!materials.has(colour)) {
                materials.set(colour, new THREE.MeshStandardMaterial({color: colour, roughness: 0.55}));
            }
            return materials.get(colour);
        };
        skeleton.parents.forEach((parent, j) => {
            const name   = skeleton.joints[j] || '';
            const isHead = /head/i.test(name);
            const joint  = new THREE.Mesh(sphere, material(sideColour(name)));
            if (isHead) joint.scale.setScalar(2.6);
            this.figure.add(joint);
            this.joints.push(joint);
            if (parent >= 0) {
                const bone = new THREE.Mesh(cylinder, material(sideColour(name)));
                this.figure.add(bone);
                this.bones.push({mesh: bone, joint: j, parent});
            }
        });
        this.hasTarget      = false;
        this.figure.visible = false;  // until showPose gives it a pose
        this.render();
    }

    // The root's path on the ground, from a [T][J][3] array (or null to drop it).
    setPath(frames) {
        if (this.path) {
            this.scene.remove(this.path);
            this.path.geometry.dispose();
            this.path = null;
        }
        if (!frames || frames.length < 2) return;
        const points = frames.map((f) => new THREE.Vector3(f[0][0], 0.009, f[0][2]));
        this.path    = new THREE.Line(
               new THREE.BufferGeometry().setFromPoints(points),
               new THREE.LineBasicMaterial({color: 0x4f9dff, transparent: true, opacity: 0.5}));
        this.scene.add(this.path);
    }

    // Poses the figure: `pose` is [J][3]. `follow` moves the camera smoothly after the root;
    // `snap` puts it there at once (a new take, a scrub).
    showPose(pose, {snap = false} = {}) {
        this.figure.visible = true;
        const up            = new THREE.Vector3(0, 1, 0);
        const dir           = new THREE.Vector3();
        pose.forEach((p, j) => this.joints[j] && this.joints[j].position.set(p[0], p[1], p[2]));
        for (const {mesh, joint, parent} of this.bones) {
            const a = pose[parent];
            const b = pose[joint];
            dir.set(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
            const length = dir.length();
            mesh.position.set(a[0], a[1], a[2]);
            mesh.scale.set(1, Math.max(length, 1e-6), 1);
            if (length > 1e-9) mesh.quaternion.setFromUnitVectors(up, dir.divideScalar(length));
        }
        const root = pose[0];
        const goal = new THREE.Vector3(root[0], LOOK_HEIGHT, root[2]);
        if (snap || !this.hasTarget) {
            this.target.copy(goal);
            this.hasTarget = true;
        } else {
            this.target.lerp(goal, 0.2);  // eased: the root bobs and sways within a stride
        }
        // The grid moves in whole cells, so its lines stay put in the world as the figure walks off.
        this.grid.position.set(
            Math.round(root[0] / GRID_CELL) * GRID_CELL, 0, Math.round(root[2] / GRID_CELL) * GRID_CELL);
        this.floor.position.x = this.grid.position.x;
        this.floor.position.z = this.grid.position.z;
        this.placeCamera();
        this.render();
    }

    placeCamera() {
        this.camera.position.setFromSpherical(this.orbit).add(this.target);
        this.camera.lookAt(this.target);
    }

    resize() {
        const w = Math.max(1, this.container.clientWidth);
        const h = Math.max(1, this.container.clientHeight);
        this.renderer.setSize(w, h, false);
        this.camera.aspect = w / h;
        this.camera.updateProjectionMatrix();
        this.render();
    }

    render() { this.renderer.render(this.scene, this.camera); }
}
