// The 3-D fin of a raygait report: the skeleton moved by one gait over its
// cycle (Russo et al. 2015, eqs. 4-6), each cell between two joint lines
// coloured by the strain of its cross-brace link (eq. 7), by that strain
// over the link's regional limit, or by the probability that the link's
// failure strain lies below it. Drawn with three.js (window.THREE).
"use strict";
(function () {
  const TAU = 2 * Math.PI;
  const VIRIDIS = [
    [68, 1, 84], [71, 44, 122], [59, 81, 139], [44, 113, 142], [33, 144, 141],
    [39, 173, 129], [92, 200, 99], [170, 220, 50], [253, 231, 37],
  ];
  const CYCLE_SECONDS = 3;

  function viridis(t) {
    const u = Math.min(1, Math.max(0, t)) * (VIRIDIS.length - 1);
    const i = Math.min(VIRIDIS.length - 2, Math.floor(u));
    const f = u - i;
    return VIRIDIS[i].map((c, k) => (c + f * (VIRIDIS[i + 1][k] - c)) / 255);
  }

  // Joint positions (mm) of every radial at cycle fraction t: eqs. 4-6 with
  // theta_rs = s theta_max sin(r Phi + s Psi - 2 pi (t + phase)) + s delta.
  function joints(scene, gait, t) {
    const th = (gait.theta_max_deg * Math.PI) / 180;
    const de = (gait.delta_deg * Math.PI) / 180;
    const phi = (TAU * gait.nc) / scene.radials;
    const psi = (TAU * gait.ns) / scene.max_segments;
    const w = TAU * (t + gait.phase);
    return scene.segments.map((segs, i) => {
      const r = i + 1;
      let [x, y] = scene.roots[i];
      let z = 0;
      const out = [[x, y, z]];
      segs.forEach(([len, beta], k) => {
        const s = k + 1;
        const theta = s * th * Math.sin(r * phi + s * psi - w) + s * de;
        x += len * Math.cos(theta) * Math.sin(beta);
        y += len * Math.cos(theta) * Math.cos(beta);
        z += len * Math.sin(theta);
        out.push([x, y, z]);
      });
      return out;
    });
  }

  // Eq. 7: (|U_rs - U_r+1,s| - rest) / rest for every link.
  function strains(scene, pos) {
    return scene.links.map((l) => {
      const a = pos[l.r - 1][l.s];
      const b = pos[l.r][l.s];
      const d = Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
      return (d - l.rest) / l.rest;
    });
  }

  function probability(region, strain) {
    if (!(strain > 0)) return 0;
    const n = region.cdf.length - 1;
    const u = (strain / region.top) * n;
    if (u >= n) return region.cdf[n];
    const i = Math.floor(u);
    return region.cdf[i] + (u - i) * (region.cdf[i + 1] - region.cdf[i]);
  }

  function values(scene, eps, mode) {
    if (mode === "share") return eps.map((e, i) => e / scene.links[i].limit);
    if (mode === "probability") {
      return eps.map((e, i) => probability(scene.regions[scene.links[i].region], e));
    }
    return eps;
  }

  const NAMES = {
    strain: "strain (%)",
    share: "strain / regional limit",
    probability: "failure probability",
  };

  function create(canvas, scene) {
    const T = window.THREE;
    const renderer = new T.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    renderer.setPixelRatio(1);
    renderer.setSize(canvas.width, canvas.height, false);
    renderer.setClearColor(0xffffff, 1);
    const view = new T.Scene();
    const camera = new T.PerspectiveCamera(35, canvas.width / canvas.height, 1, 1e5);
    camera.up.set(0, 0, 1);

    const cells = scene.links.length;
    const cellPos = new Float32Array(cells * 18);
    const cellCol = new Float32Array(cells * 18);
    const cellGeom = new T.BufferGeometry();
    cellGeom.setAttribute("position", new T.BufferAttribute(cellPos, 3));
    cellGeom.setAttribute("color", new T.BufferAttribute(cellCol, 3));
    const cellMat = new T.MeshBasicMaterial({ vertexColors: true, side: T.DoubleSide });
    view.add(new T.Mesh(cellGeom, cellMat));

    const nseg = scene.segments.reduce((n, s) => n + s.length, 0);
    const linePos = new Float32Array(nseg * 6);
    const lineGeom = new T.BufferGeometry();
    lineGeom.setAttribute("position", new T.BufferAttribute(linePos, 3));
    view.add(new T.LineSegments(lineGeom, new T.LineBasicMaterial({ color: 0x1a1a2e })));

    let cx = 0, cy = 0, n = 0;
    joints(scene, { theta_max_deg: 0, nc: 0, ns: 0, delta_deg: 0, phase: 0 }, 0)
      .flat()
      .forEach(([x, y]) => { cx += x; cy += y; n += 1; });
    const target = new T.Vector3(cx / n, cy / n, 0);
    const orbit = { az: -0.9, el: 0.22, dist: 1.45 * scene.chord_mm };

    const state = {
      gait: null, phase: 0, playing: false, mode: "strain", range: [0, 1],
      start: 0, startPhase: 0, listeners: [],
    };

    function place() {
      const c = Math.cos(orbit.el);
      camera.position.set(
        target.x + orbit.dist * c * Math.cos(orbit.az),
        target.y + orbit.dist * c * Math.sin(orbit.az),
        target.z + orbit.dist * Math.sin(orbit.el),
      );
      camera.lookAt(target);
    }

    function range() {
      if (state.mode === "probability") return [0, 1];
      let lo = 0, hi = 0;
      for (let k = 0; k < 48; k += 1) {
        const v = values(scene, strains(scene, joints(scene, state.gait, k / 48)), state.mode);
        v.forEach((x) => { lo = Math.min(lo, x); hi = Math.max(hi, x); });
      }
      if (state.mode === "share") hi = Math.max(hi, 1);
      return hi > lo ? [lo, hi] : [lo, lo + 1e-9];
    }

    function draw() {
      const pos = joints(scene, state.gait, state.phase);
      const v = values(scene, strains(scene, pos), state.mode);
      const [lo, hi] = state.range;
      scene.links.forEach((l, i) => {
        const quad = [pos[l.r - 1][l.s - 1], pos[l.r][l.s - 1], pos[l.r][l.s], pos[l.r - 1][l.s]];
        const tri = [quad[0], quad[1], quad[2], quad[0], quad[2], quad[3]];
        const col = viridis((v[i] - lo) / (hi - lo));
        tri.forEach((p, k) => {
          cellPos.set(p, i * 18 + k * 3);
          cellCol.set(col, i * 18 + k * 3);
        });
      });
      let at = 0;
      pos.forEach((radial) => {
        for (let s = 1; s < radial.length; s += 1) {
          linePos.set(radial[s - 1], at);
          linePos.set(radial[s], at + 3);
          at += 6;
        }
      });
      cellGeom.attributes.position.needsUpdate = true;
      cellGeom.attributes.color.needsUpdate = true;
      lineGeom.attributes.position.needsUpdate = true;
      cellGeom.computeBoundingSphere();
      lineGeom.computeBoundingSphere();
      place();
      renderer.render(view, camera);
      state.listeners.forEach((f) => f(state));
    }

    function tick(now) {
      if (state.playing) {
        state.phase = (state.startPhase + (now - state.start) / (1000 * CYCLE_SECONDS)) % 1;
        draw();
      }
      window.requestAnimationFrame(tick);
    }

    let drag = null;
    canvas.addEventListener("pointerdown", (e) => { drag = [e.clientX, e.clientY]; });
    window.addEventListener("pointerup", () => { drag = null; });
    window.addEventListener("pointermove", (e) => {
      if (!drag) return;
      orbit.az -= 0.01 * (e.clientX - drag[0]);
      orbit.el = Math.max(-1.5, Math.min(1.5, orbit.el + 0.01 * (e.clientY - drag[1])));
      drag = [e.clientX, e.clientY];
      draw();
    });
    canvas.addEventListener("wheel", (e) => {
      e.preventDefault();
      orbit.dist = Math.max(0.3 * scene.chord_mm, Math.min(20 * scene.chord_mm, orbit.dist * Math.exp(0.001 * e.deltaY)));
      draw();
    }, { passive: false });

    const player = {
      scene,
      renderer,
      joints: (t) => joints(scene, state.gait, t),
      strains: (t) => strains(scene, joints(scene, state.gait, t)),
      state,
      setGait(gait) {
        state.gait = gait;
        state.range = range();
        draw();
      },
      setMode(mode) {
        state.mode = mode;
        state.range = range();
        draw();
      },
      setPhase(p) {
        state.playing = false;
        state.phase = p;
        draw();
      },
      play() {
        state.playing = true;
        state.start = performance.now();
        state.startPhase = state.phase;
        draw();
      },
      pause() {
        state.playing = false;
        draw();
      },
      onDraw(f) { state.listeners.push(f); },
    };
    window.requestAnimationFrame(tick);
    return player;
  }

  // Wires the page's controls (#play, #cycle, #color-by, the colour bar
  // and the gait line) to a player.
  function controls(player) {
    const play = document.getElementById("play");
    const cycle = document.getElementById("cycle");
    const text = document.getElementById("cycle-text");
    const mode = document.getElementById("color-by");
    const gaitText = document.getElementById("gait-text");
    const bar = document.getElementById("cb-bar");
    bar.style.background = "linear-gradient(to right, " +
      VIRIDIS.map((c) => `rgb(${c.join(",")})`).join(", ") + ")";
    const fmt = (m, v) => (m === "strain" ? (100 * v).toFixed(2) : v.toFixed(2));
    player.onDraw((s) => {
      play.textContent = s.playing ? "pause" : "play";
      cycle.value = String(Math.round(1000 * s.phase));
      text.textContent = s.phase.toFixed(2);
      document.getElementById("cb-lo").textContent = fmt(s.mode, s.range[0]);
      document.getElementById("cb-hi").textContent = fmt(s.mode, s.range[1]);
      document.getElementById("cb-name").textContent = NAMES[s.mode];
      if (s.gait) gaitText.textContent = s.gait.label;
    });
    play.addEventListener("click", () => (player.state.playing ? player.pause() : player.play()));
    cycle.addEventListener("input", () => player.setPhase(Number(cycle.value) / 1000));
    mode.addEventListener("change", () => player.setMode(mode.value));
  }

  window.RaygaitFin = { create, controls, joints, strains };
})();
