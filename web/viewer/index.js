// Bundle entry: exposes the viewer as window.GarmentViewer (createViewer, Viewer, base64ToArrayBuffer).
import { Viewer, createViewer, base64ToArrayBuffer } from './viewer.js';

const api = { Viewer, createViewer, base64ToArrayBuffer };
if (typeof window !== 'undefined') window.GarmentViewer = api;
export default api;
