// EXT_materials_scratched_anisotropy for glTF-Transform: read and write the extension so that
// gltf-transform pipelines (copy, prune, dedup, texture resizing, GLB packing, ...) keep it.
//
//   import { NodeIO } from '@gltf-transform/core';
//   import { ALL_EXTENSIONS } from '@gltf-transform/extensions';
//   import { ScratchedAnisotropyExtension } from './scratched-anisotropy.mjs';
//   const io = new NodeIO().registerExtensions([...ALL_EXTENSIONS, ScratchedAnisotropyExtension]);
//
// With the gltf-transform command line: `gltf-transform --config tools/node/gltf-transform.config.mjs ...`.
//
// The extension object is kept exactly: every property present in the file (including ones this
// module does not know, and none that were absent) is written back as read. The scratch map is a
// real texture reference, so prune keeps it, dedup merges it, resizing and compression see it, and
// its textureInfo keeps texCoord, sampler and KHR_texture_transform (when that extension is
// registered too). Only `index` changes, to wherever the texture lands.
import { Extension, ExtensionProperty, PropertyType, TextureChannel } from '@gltf-transform/core';
import { TextureInfo } from '@gltf-transform/core';

export const EXTENSION_NAME = 'EXT_materials_scratched_anisotropy';
const KHR_TEXTURE_TRANSFORM = 'KHR_texture_transform';
const TRANSFORM_DEFAULTS = { offset: [0, 0], rotation: 0, scale: [1, 1] };

function eq(a, b) { return a.length === b.length && a.every((value, i) => value === b[i]); }

function sameTransform(a, b) {
  const value = (def, key) => JSON.stringify(def[key] !== undefined ? def[key] : TRANSFORM_DEFAULTS[key]);
  return ['offset', 'rotation', 'scale', 'texCoord'].every((key) => value(a, key) === value(b, key));
}
const { R, G, B } = TextureChannel;

/** The extension object on one Material: its plain properties and the scratch map. */
export class ScratchedAnisotropy extends ExtensionProperty {
  static EXTENSION_NAME = EXTENSION_NAME;

  init() {
    this.extensionName = EXTENSION_NAME;
    this.propertyType = 'ScratchedAnisotropy';
    this.parentTypes = [PropertyType.MATERIAL];
  }

  getDefaults() {
    return Object.assign(super.getDefaults(), {
      values: {},               // every property of the JSON object except scratchTexture, verbatim
      // "...NormalTexture": glTF-Transform's prune keeps TANGENT for texture slots named so.
      scratchNormalTexture: null,
      scratchNormalTextureInfo: new TextureInfo(this.graph, 'scratchNormalTextureInfo'),
      scratchTextureExtra: {},  // scratchTexture's properties other than index, texCoord, extensions
      scratchTexCoordWritten: false,
      scratchTransformDef: null, // the file's KHR_texture_transform object, restored when unchanged
      scratchTexCoordRead: 0,    // the file's textureInfo texCoord (0 when absent)
      scratchTexCoordUsed: 0,    // the set the map reads: KHR_texture_transform's texCoord overrides
    });
  }

  /** The properties (distribution, exponents, ...) as a plain object; scratchTexture excluded. */
  getValues() { return this.get('values'); }
  setValues(values) { return this.set('values', values); }

  /** The scratch map (a tangent-space normal map, linear RGB). */
  getScratchTexture() { return this.getRef('scratchNormalTexture'); }
  setScratchTexture(texture) { return this.setRef('scratchNormalTexture', texture, { channels: R | G | B }); }
  getScratchTextureInfo() { return this.getRef('scratchNormalTexture') ? this.getRef('scratchNormalTextureInfo') : null; }

  /** scratchTexture.scale and any other property of the textureInfo, verbatim. */
  getScratchTextureExtra() { return this.get('scratchTextureExtra'); }
  setScratchTextureExtra(extra) { return this.set('scratchTextureExtra', extra); }
}

/** Registers EXT_materials_scratched_anisotropy with a glTF-Transform Document or NodeIO. */
export class ScratchedAnisotropyExtension extends Extension {
  static EXTENSION_NAME = EXTENSION_NAME;
  extensionName = EXTENSION_NAME;
  prereadTypes = [PropertyType.MESH];
  prewriteTypes = [PropertyType.MESH];

  createScratchedAnisotropy() { return new ScratchedAnisotropy(this.document.getGraph()); }

  read(_context) { return this; }

  // glTF-Transform runs extensions in name order, so this runs before KHR_texture_transform's
  // write(), which would rewrite the scratch map's transform without its default-valued properties
  // and without the texCoord moved in preread(). Write that transform here instead (the file's own
  // object when it still means the same), and take the textureInfo out of KHR_texture_transform's
  // hands. While the map reads the same set, the file's textureInfo texCoord comes back too; after
  // prune renumbered the sets, the moved form (texCoord on the textureInfo) is the correct one.
  write(context) {
    for (const [infoDef, property, info] of this._written || []) {
      const transform = info.getExtension(KHR_TEXTURE_TRANSFORM);
      if (!transform) continue;
      context.textureInfoDefMap.delete(info);
      const original = property.get('scratchTransformDef');
      const same = (infoDef.texCoord || 0) === property.get('scratchTexCoordUsed');
      const def = {};
      if (!eq(transform.getOffset(), [0, 0])) def.offset = transform.getOffset();
      if (transform.getRotation() !== 0) def.rotation = transform.getRotation();
      if (!eq(transform.getScale(), [1, 1])) def.scale = transform.getScale();
      if (same && original && original.texCoord !== undefined) def.texCoord = original.texCoord;
      infoDef.extensions = { ...(infoDef.extensions || {}),
        [KHR_TEXTURE_TRANSFORM]: original && sameTransform(def, original) ? structuredClone(original) : def };
      if (same) {
        if (property.get('scratchTexCoordWritten')) infoDef.texCoord = property.get('scratchTexCoordRead');
        else delete infoDef.texCoord;
      }
    }
    return this;
  }

  preread(context) {
    const json = context.jsonDoc.json;
    const textureDefs = json.textures || [];
    (json.materials || []).forEach((materialDef, materialIndex) => {
      const def = materialDef.extensions && materialDef.extensions[EXTENSION_NAME];
      if (!def) return;
      const property = this.createScratchedAnisotropy();
      context.materials[materialIndex].setExtension(EXTENSION_NAME, property);
      const { scratchTexture, ...values } = def;
      property.setValues(structuredClone(values));
      if (scratchTexture !== undefined) {
        const { index, texCoord, extensions, ...extra } = scratchTexture;
        property.setScratchTexture(context.textures[textureDefs[index].source]);
        context.setTextureInfo(property.getScratchTextureInfo(), scratchTexture);
        property.setScratchTextureExtra(structuredClone(extra));
        property.set('scratchTexCoordWritten', texCoord !== undefined);
        const transform = extensions && extensions[KHR_TEXTURE_TRANSFORM];
        property.set('scratchTransformDef', transform ? structuredClone(transform) : null);
        property.set('scratchTexCoordRead', texCoord || 0);
        property.set('scratchTexCoordUsed', transform && transform.texCoord !== undefined ? transform.texCoord
          : texCoord || 0);
        if (transform && transform.texCoord !== undefined) {
          // The set the map reads goes onto the TextureInfo, where prune and its TEXCOORD
          // renumbering look (they read TextureInfo texCoord only); write() puts it back.
          property.getScratchTextureInfo().setTexCoord(transform.texCoord);
          delete transform.texCoord;
        }

      }
    });
    return this;
  }

  prewrite(context) {
    const json = context.jsonDoc.json;
    this._written = [];
    for (const material of this.document.getRoot().listMaterials()) {
      const property = material.getExtension(EXTENSION_NAME);
      if (!property) continue;
      const materialDef = json.materials[context.materialIndexMap.get(material)];
      const def = { ...structuredClone(property.getValues()) };
      const texture = property.getScratchTexture();
      if (texture) {
        const info = property.getScratchTextureInfo();
        const infoDef = context.createTextureInfoDef(texture, info);
        // The same object: KHR_texture_transform's write() adds its extension object to it.
        def.scratchTexture = Object.assign(infoDef, structuredClone(property.getScratchTextureExtra()));
        this._written.push([infoDef, property, info]);
      }
      materialDef.extensions = materialDef.extensions || {};
      materialDef.extensions[EXTENSION_NAME] = def;
    }
    return this;
  }
}
