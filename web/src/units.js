// Display units: the API speaks SI (m, rad); the page shows the file's units (scene.units).
const LENGTH = { m: 1, cm: 100, mm: 1000, in: 1 / 0.0254, ft: 1 / 0.3048 };
const ANGLE = { rad: 1, deg: 180 / Math.PI };

export class Units {
  constructor(units = {}) {
    this.length = units.length in LENGTH ? units.length : 'm';
    this.angle = units.angle in ANGLE ? units.angle : 'rad';
  }

  /** metres -> the file's length unit */
  toLength(m) { return m * LENGTH[this.length]; }
  fromLength(v) { return v / LENGTH[this.length]; }
  toAngle(rad) { return rad * ANGLE[this.angle]; }
  fromAngle(v) { return v / ANGLE[this.angle]; }

  lengthText(m, digits = 1) { return `${this.toLength(m).toFixed(digits)} ${this.length}`; }
  angleText(rad, digits = 2) { return `${this.toAngle(rad).toFixed(digits)} ${this.angle}`; }
}

export const deg = (rad) => (rad * 180) / Math.PI;
/** distance in cm, as the panel shows it */
export const cmText = (m) => (Number.isFinite(m) ? `${(m * 100).toFixed(1)} cm` : '–');
