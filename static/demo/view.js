// Drawing the field on a canvas: walls, the STA wave (active neurons), the LTA as a heat
// map scaled to the largest LTA on the map, the robot's path, the start and the goal.

const COLOURS = {
  free: [24, 29, 40],
  wall: [96, 104, 120],
  wave: [94, 200, 229],
  path: "#f2c14e",
  robot: "#ffffff",
  start: "#4cd38a",
  goal: "#ff6b6b",
};

// LTA 0 -> the free colour, the largest LTA -> light (the paper's fig. 2: light = large).
function heat(t) {
  const a = COLOURS.free;
  return [a[0] + (250 - a[0]) * t, a[1] + (214 - a[1]) * t, a[2] + (120 - a[2]) * t];
}

export class View {
  constructor(canvas) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.cell = 12;
  }

  // The cell size that fits rows x cols into the canvas's box.
  fit(rows, cols, width, height) {
    this.cell = Math.max(4, Math.floor(Math.min(width / cols, height / rows)));
    this.canvas.width = cols * this.cell;
    this.canvas.height = rows * this.cell;
  }

  // The (row, col) under a client point, or null off the map.
  cellAt(clientX, clientY, rows, cols) {
    const box = this.canvas.getBoundingClientRect();
    const c = Math.floor(((clientX - box.left) / box.width) * cols);
    const r = Math.floor(((clientY - box.top) / box.height) * rows);
    return r >= 0 && r < rows && c >= 0 && c < cols ? [r, c] : null;
  }

  // Client coordinates of a cell's centre (what a test clicks).
  clientXY(r, c, rows, cols) {
    const box = this.canvas.getBoundingClientRect();
    return [box.left + ((c + 0.5) / cols) * box.width, box.top + ((r + 0.5) / rows) * box.height];
  }

  // show: "both" (waves over the LTA), "sta" or "lta".
  draw({ free, rows, cols, field, start, goal, path, show }) {
    const { ctx, cell } = this;
    const image = ctx.createImageData(cols, rows);
    let top = 0;
    if (show !== "sta") for (let i = 0; i < field.lta.length; i++) top = Math.max(top, field.lta[i]);
    for (let i = 0; i < rows * cols; i++) {
      let rgb = COLOURS.free;
      if (!free[i]) rgb = COLOURS.wall;
      else {
        if (show !== "sta" && top > 0) rgb = heat(field.lta[i] / top);
        if (show !== "lta" && field.sta[i] > 0) rgb = COLOURS.wave;
      }
      image.data.set([rgb[0], rgb[1], rgb[2], 255], 4 * i);
    }
    // one pixel per cell, scaled up without smoothing: crisp cells at every size
    const small = new OffscreenCanvas(cols, rows);
    small.getContext("2d").putImageData(image, 0, 0);
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(small, 0, 0, cols * cell, rows * cell);
    for (const [at, colour] of [
      [start, COLOURS.start],
      [goal, COLOURS.goal],
    ]) {
      ctx.fillStyle = colour;
      ctx.fillRect(at[1] * cell, at[0] * cell, cell, cell);
    }
    if (path.length > 1) {
      ctx.strokeStyle = COLOURS.path;
      ctx.lineWidth = Math.max(2, cell / 4);
      ctx.lineJoin = "round";
      ctx.beginPath();
      path.forEach(([r, c], k) => {
        const x = (c + 0.5) * cell;
        const y = (r + 0.5) * cell;
        if (k === 0) ctx.moveTo(x, y);
        else ctx.lineTo(x, y);
      });
      ctx.stroke();
      const [r, c] = path[path.length - 1]; // the robot, where it has walked to
      ctx.fillStyle = COLOURS.robot;
      ctx.beginPath();
      ctx.arc((c + 0.5) * cell, (r + 0.5) * cell, Math.max(3, cell * 0.45), 0, 2 * Math.PI);
      ctx.fill();
    }
  }
}
