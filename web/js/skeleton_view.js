// The 3-D view: a stick figure of the motion's skeleton (thin cylinders between each joint and its
// parent, a sphere per joint), a ground grid, the root's path on the ground and a camera that
// follows the root. Positions are metres, Y up, as in the `.json` motion format (docs/formats.md).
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
        this.joints    = [];
        this.bones     = [];
        this.parents   = [];
        this.target    = new THREE.Vector3(0, LOOK_HEIGHT, 0);
        this.hasTarget = false;
        this.placeCamera();

        new ResizeObserver(() => this.resize()).observe(container);
        this.resize();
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
        const points = frames.map((f) => new THREE.Vector3(f[0][0], 0.003, f[0][2]));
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
        this.camera.position.copy(this.target).add(CAMERA_OFFSET);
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
