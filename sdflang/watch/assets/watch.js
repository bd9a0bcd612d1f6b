// sdflang watch: draws the served scene in WebGL2 as Shadertoy does, swaps programs on every
// build pushed over /events, shows errors over the last good picture, and sets the scene's
// params from sliders (uniforms: moving one compiles nothing).
"use strict";
(function () {
  const canvas = document.getElementById("view");
  const overlay = document.getElementById("overlay");
  const gl = canvas.getContext("webgl2", {antialias: false, preserveDrawingBuffer: true, premultipliedAlpha: false});
  const state = {
    scene: null,       // the build being drawn (as /scene.json gives it)
    program: null,     // its WebGL program and uniform locations
    pending: null,     // a build whose program is being compiled, to be drawn once it is ready
    moving: false,     // whether its picture changes with time (else it is drawn again only on a change)
    dirty: true,       // a change since the last frame: a slider, the mouse, a texture, the size
    version: 0,        // the version drawn
    latest: 0,         // the latest version received
    params: {},        // param name -> slider value
    view: "color",
    paused: false, time: 0, start: performance.now(), last: performance.now(), frame: 0,
    mouse: [0, 0, 0, 0], dragging: false, scale: 1,
    compiles: 0,       // programs the browser compiled
    drawn: {},         // version -> Date.now() when its first frame was finished
    received: {},      // version -> Date.now() when its build arrived
    compiled: {},      // version -> Date.now() when its program was ready
    issued: {},        // version -> Date.now() when its first frame was asked for
    overlay: "",
    fps: 0,
  };
  window.sdfWatch = state;
  if (!gl) { show("WebGL2 is not available in this browser"); return; }

  function show(text) { state.overlay = text; overlay.textContent = text; overlay.hidden = !text; }

  // --- programs -------------------------------------------------------------------------------

  function fragmentFor(scene, view) {
    const id = scene.views.indexOf(view);
    const source = scene.program.fragment;
    return id > 0 ? source.replace(scene.view_define, "#define SDF_VIEW " + id) : source;
  }

  // Compiling and linking are only asked for here; whether they worked is read in finish(),
  // once the program is ready. With KHR_parallel_shader_compile the browser compiles in the
  // background and the page asks COMPLETION_STATUS_KHR each animation frame instead of
  // blocking in getProgramParameter.
  const parallel = gl.getExtension("KHR_parallel_shader_compile");

  function startProgram(scene, view) {
    const shaders = [[gl.VERTEX_SHADER, scene.program.vertex], [gl.FRAGMENT_SHADER, fragmentFor(scene, view)]]
      .map(([type, source]) => {
        const shader = gl.createShader(type);
        gl.shaderSource(shader, source);
        gl.compileShader(shader);
        return shader;
      });
    const program = gl.createProgram();
    shaders.forEach(shader => gl.attachShader(program, shader));
    gl.bindAttribLocation(program, 0, "position");
    gl.linkProgram(program);
    return {program: program, shaders: shaders};
  }

  function drop(started) {
    started.shaders.forEach(shader => gl.deleteShader(shader));
    gl.deleteProgram(started.program);
  }

  function ready(started) {
    return !parallel || gl.getProgramParameter(started.program, parallel.COMPLETION_STATUS_KHR);
  }

  function finish(started) {
    const program = started.program;
    const linked = gl.getProgramParameter(program, gl.LINK_STATUS);
    const log = linked ? "" : started.shaders.map(s => gl.getShaderInfoLog(s) || "").join("") +
                              (gl.getProgramInfoLog(program) || "");
    started.shaders.forEach(shader => gl.deleteShader(shader));
    if (!linked) {
      gl.deleteProgram(program);
      return {log: log};
    }
    const locations = {};
    const count = gl.getProgramParameter(program, gl.ACTIVE_UNIFORMS);
    for (let i = 0; i < count; i++) {
      const name = gl.getActiveUniform(program, i).name.replace(/\[0\]$/, "");
      locations[name] = gl.getUniformLocation(program, name);
    }
    return {program: program, locations: locations};
  }

  function reportGlslError(scene, log, view) {
    fetch("/glsl-error", {method: "POST", headers: {"Content-Type": "application/json"},
                          body: JSON.stringify({version: scene.version, log: log, view: view})})
      .then(r => r.ok ? r.json() : {formatted: []})
      .then(answer => show("the browser's GLSL compiler rejected build " + scene.version +
                           " (a bug in sdflang; the last good picture keeps running):\n\n" +
                           (answer.formatted.length ? answer.formatted.join("\n") : log)));
  }

  // Draw ``scene`` once its program is ready (the one being compiled before is dropped). While
  // it compiles, the last picture stays on the canvas but no frame of the old program is
  // drawn: on a CPU renderer they would take the processor the compile needs. A shader the
  // browser rejects is shown as an error and the old program goes on.
  function install(scene, clears) {
    if (state.pending) drop(state.pending.started);
    state.pending = {scene: scene, view: state.view, clears: clears, started: startProgram(scene, state.view)};
    poll();
  }

  function poll() {
    const pending = state.pending;
    if (!pending || !ready(pending.started)) return false;
    state.pending = null;
    const made = finish(pending.started);
    if (!made.program) { reportGlslError(pending.scene, made.log, pending.view); return false; }
    if (state.program) gl.deleteProgram(state.program.program);
    state.program = made;
    state.scene = pending.scene;
    state.version = pending.scene.version;
    state.compiles += 1;
    if (!(pending.scene.version in state.compiled)) state.compiled[pending.scene.version] = Date.now();
    state.moving = moves(made.locations, pending.scene.glsl);
    sliders(pending.scene.params);
    views(pending.scene.views);
    if (pending.clears && pending.scene.version === state.latest) show("");  // not a later build's errors
    frame(performance.now());  // the new program's first frame at once, not at the next animation frame
    return true;
  }

  // Whether a program's picture changes from frame to frame by itself: it reads the time or
  // the date, or iFrame other than in the compiler's loop guards (min(iFrame, 0), which is 0).
  // A still picture is drawn again only when something changes, so that between saves the
  // processor is free (on a CPU renderer a redraw of the same picture takes all of it).
  function moves(locations, glsl) {
    if (["iTime", "iTimeDelta", "iFrameRate", "iDate"].some(name => locations[name])) return true;
    const code = glsl.replace(/\/\*[\s\S]*?\*\//g, "").replace(/\/\/.*$/gm, "");
    return (code.match(/\biFrame\b/g) || []).length > (code.match(/\bmin\(iFrame, 0\)/g) || []).length;
  }

  function receive(doc) {
    if (doc.version <= state.latest) return;
    state.latest = doc.version;
    state.received[doc.version] = Date.now();
    if (!doc.ok) {
      show(doc.formatted.join("\n") + "\n\n(the last good picture keeps running)");
      if (!state.program && !state.pending && doc.last_good) install(doc.last_good, false);
      return;
    }
    install(doc, true);
  }

  // --- sliders and menus ----------------------------------------------------------------------

  function sliders(params) {
    const box = document.getElementById("params");
    const key = JSON.stringify(params.map(p => [p.name, p.low, p.high, p.step]));
    if (box.dataset.key === key) return;
    box.dataset.key = key;
    box.textContent = "";
    const kept = {};
    for (const p of params) {
      const old = state.params[p.name];
      const value = old !== undefined && old >= p.low && old <= p.high ? old : p.value;
      kept[p.name] = value;
      const label = document.createElement("label");
      const input = document.createElement("input");
      const shown = document.createElement("span");
      input.type = "range";
      input.min = p.low; input.max = p.high;
      input.step = p.step || "any";
      input.value = value;
      input.dataset.param = p.name;
      shown.textContent = Number(value).toPrecision(4);
      input.addEventListener("input", () => {
        state.params[p.name] = parseFloat(input.value);
        state.dirty = true;
        shown.textContent = Number(input.value).toPrecision(4);
      });
      label.append(p.name, input, shown);
      box.append(label);
    }
    state.params = kept;
  }

  function views(names) {
    const menu = document.getElementById("view-menu");
    document.getElementById("view-label").hidden = names.length === 0;
    if (menu.dataset.key === names.join()) return;
    menu.dataset.key = names.join();
    menu.textContent = "";
    for (const name of names) menu.append(new Option(name, name, false, name === state.view));
  }

  document.getElementById("view-menu").addEventListener("change", event => {
    state.view = event.target.value;
    if (state.pending) install(state.pending.scene, state.pending.clears);
    else if (state.scene) install(state.scene, false);
  });
  document.getElementById("scale").addEventListener("change", event => {
    state.scale = parseFloat(event.target.value);
    state.dirty = true;
  });
  const pause = document.getElementById("pause");
  const scrub = document.getElementById("time");
  pause.addEventListener("click", () => {
    state.paused = !state.paused;
    pause.textContent = state.paused ? "play" : "pause";
    state.start = performance.now() - state.time * 1000;
    state.dirty = true;
  });
  scrub.addEventListener("input", () => {
    state.time = parseFloat(scrub.value);
    state.start = performance.now() - state.time * 1000;
    state.dirty = true;
  });

  // Shadertoy's iMouse: xy the pointer while a button is down, zw where it went down
  // (negative once released), in pixels from the bottom left.
  function mousePixel(event) {
    const box = canvas.getBoundingClientRect();
    return [(event.clientX - box.left) * canvas.width / box.width,
            (box.bottom - event.clientY) * canvas.height / box.height];
  }
  canvas.addEventListener("pointerdown", event => {
    const [x, y] = mousePixel(event);
    state.mouse = [x, y, x, y];
    state.dragging = true;
    state.dirty = true;
    canvas.setPointerCapture(event.pointerId);
  });
  canvas.addEventListener("pointermove", event => {
    if (!state.dragging) return;
    const [x, y] = mousePixel(event);
    state.mouse[0] = x; state.mouse[1] = y;
    state.dirty = true;
  });
  canvas.addEventListener("pointerup", () => {
    state.dragging = false;
    state.mouse[2] = -Math.abs(state.mouse[2]); state.mouse[3] = -Math.abs(state.mouse[3]);
    state.dirty = true;
  });

  // --- textures -------------------------------------------------------------------------------

  const channels = [null, null, null, null];
  [0, 1, 2, 3].forEach(unit => {
    const image = new Image();
    image.onload = () => {
      const texture = gl.createTexture();
      gl.activeTexture(gl.TEXTURE0 + unit);
      gl.bindTexture(gl.TEXTURE_2D, texture);
      gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, true);
      gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA8, gl.RGBA, gl.UNSIGNED_BYTE, image);
      gl.generateMipmap(gl.TEXTURE_2D);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR_MIPMAP_LINEAR);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.REPEAT);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.REPEAT);
      channels[unit] = {texture: texture, width: image.width, height: image.height};
      state.dirty = true;
    };
    image.src = "/channels/" + unit + ".png";
  });

  // --- frames ---------------------------------------------------------------------------------

  const triangles = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, triangles);
  gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([-1, -1, 1, -1, -1, 1, -1, 1, 1, -1, 1, 1]), gl.STATIC_DRAW);
  gl.enableVertexAttribArray(0);
  gl.vertexAttribPointer(0, 2, gl.FLOAT, false, 0, 0);
  gl.disable(gl.DITHER);

  let counted = 0, since = performance.now();

  function size() {
    const scale = (window.devicePixelRatio || 1) * state.scale;
    return [Math.max(1, Math.round(canvas.clientWidth * scale)), Math.max(1, Math.round(canvas.clientHeight * scale))];
  }

  function draw(now) {
    requestAnimationFrame(draw);
    if (state.pending) { poll(); return; }  // poll() draws the new program's first frame when ready
    const [width, height] = size();
    if (state.program && (state.moving || state.dirty || canvas.width !== width || canvas.height !== height)) frame(now);
    count(now);
  }

  function frame(now) {
    const [width, height] = size();
    if (canvas.width !== width || canvas.height !== height) { canvas.width = width; canvas.height = height; }
    if (!state.program) return;
    state.dirty = false;
    if (!state.paused) {
      state.time = (now - state.start) / 1000;
      scrub.value = state.time % 60;
    }
    document.getElementById("time-shown").textContent = state.time.toFixed(2) + " s";
    const delta = Math.max((now - state.last) / 1000, 1e-6);
    state.last = now;
    const at = state.program.locations;
    const set = (name, apply) => { if (at[name]) apply(at[name]); };
    gl.useProgram(state.program.program);
    set("iResolution", l => gl.uniform3f(l, width, height, 1));
    set("iTime", l => gl.uniform1f(l, state.time));
    set("iTimeDelta", l => gl.uniform1f(l, delta));
    set("iFrameRate", l => gl.uniform1f(l, 1 / delta));
    set("iFrame", l => gl.uniform1i(l, state.frame));
    set("iMouse", l => gl.uniform4fv(l, state.mouse));
    const date = new Date();
    set("iDate", l => gl.uniform4f(l, date.getFullYear(), date.getMonth(), date.getDate(),
                                   date.getHours() * 3600 + date.getMinutes() * 60 + date.getSeconds()));
    const resolutions = [];
    channels.forEach((channel, unit) => {
      set("iChannel" + unit, l => gl.uniform1i(l, unit));
      resolutions.push(channel ? channel.width : 0, channel ? channel.height : 0, 1);
    });
    set("iChannelResolution", l => gl.uniform3fv(l, new Float32Array(resolutions)));
    for (const p of state.scene.params) set(p.uniform, l => gl.uniform1f(l, state.params[p.name]));
    gl.viewport(0, 0, width, height);
    const first = !(state.version in state.drawn);
    if (first) state.issued[state.version] = Date.now();
    gl.drawArrays(gl.TRIANGLES, 0, 6);
    state.frame += 1;
    if (first) {
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));  // waits for the frame
      state.drawn[state.version] = Date.now();
    }
    counted += 1;
  }

  // Frames drawn per second; "still" while a picture that does not move is not redrawn.
  function count(now) {
    if (now - since < 1000) return;
    state.fps = counted * 1000 / (now - since);
    document.getElementById("fps").textContent = state.fps > 0 || state.moving ? state.fps.toFixed(1) + " fps" : "still";
    counted = 0; since = now;
  }
  requestAnimationFrame(draw);

  // The picture as numbers, for tools that check what the page draws.
  state.sample = function () {
    const w = canvas.width, h = canvas.height, pixels = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
    let r = 0, g = 0, b = 0, lit = 0, digest = 0;
    for (let i = 0; i < pixels.length; i += 4) {
      r += pixels[i]; g += pixels[i + 1]; b += pixels[i + 2];
      if (pixels[i] + pixels[i + 1] + pixels[i + 2] > 30) lit += 1;
      digest = (digest * 31 + pixels[i] * 7 + pixels[i + 1] * 3 + pixels[i + 2]) >>> 0;
    }
    const n = w * h;
    return {version: state.version, width: w, height: h, mean: [r / n, g / n, b / n], lit: lit / n, digest: digest};
  };

  // --- the push channel -----------------------------------------------------------------------

  const status = document.getElementById("status");
  const events = new EventSource("/events");
  events.addEventListener("scene", event => receive(JSON.parse(event.data)));
  events.addEventListener("open", () => { status.textContent = "live"; status.className = ""; });
  events.addEventListener("error", () => { status.textContent = "disconnected: retrying"; status.className = "disconnected"; });
})();
