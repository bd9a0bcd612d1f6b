// The thesis's own figure 4.5 shader (Shadertoy Image tab), assembled from its listings in
// chapters 3 and 4: SphereMarching with PASOS = 128, EPSILON = 0.001, MAXIMO = 20, the test
// radio < EPSILON, forward-difference normals with h = EPSILON (4 evaluations), Phong with the
// point light (3, 3, 1) and the directional light towards (-1, 0, 0), h_3(x) = x^8, a push of
// 0.1 along the normal, and a shadow march towards each light for every hit (no n.l test).
// The listings' mistakes are fixed as little as runs: `return MAXIMO` after the loop (it was
// inside it), `normal` and `dst_luz_1` declared, dot01 divides by the lengths (it divided by
// normalize()), f_difusa (the attenuation, never defined) is 1, and the reflection uses the
// direction from the light. It is the baseline the GPU timings of docs/accuracy.md compare
// against ("the thesis's own shader").
#define PASOS 128
#define EPSILON 0.001
#define MAXIMO 20.0

float escena_sdf(vec3 rayo) {
    vec3 pt = rayo - vec3(0.0, -0.3, 0.0);
    vec3 n = normalize(vec3(0.0, 1.0, 0.0));
    return min(dot(pt, n), length(rayo) - 0.2);
}

float SphereMarching(in vec3 ojo, in vec3 direccion, float distancia_maxima) {
    float distancia = 0.0;
    for (int i = 0; i < PASOS; ++i) {
        vec3 rayo = ojo + direccion * distancia;
        float radio = escena_sdf(rayo);
        if (radio < EPSILON) {
            return distancia;
        }
        distancia += radio;
        if (distancia > distancia_maxima) break;
    }
    return distancia_maxima;
}

vec3 Normal(vec3 p) {
    float fxxyz = escena_sdf(p);
    float fxhyz = escena_sdf(p + vec3(EPSILON, 0.0, 0.0));
    float fxyhz = escena_sdf(p + vec3(0.0, EPSILON, 0.0));
    float fxyzh = escena_sdf(p + vec3(0.0, 0.0, EPSILON));
    return normalize(vec3((fxhyz - fxxyz) / EPSILON, (fxyhz - fxxyz) / EPSILON, (fxyzh - fxxyz) / EPSILON));
}

float h3(float h) { return pow(h, pow(2.0, 3.0)); }

float dot01(vec3 a, vec3 b) { return max(dot(a, b) / (length(a) * length(b)), 0.0); }

float ModeloIluminacion(vec3 direccion, vec3 p) {
    vec3 normal = Normal(p);
    p = p + normal * 0.1;
    float intensidad = 0.2;
    vec3 posicion_luz_1 = vec3(3.0, 3.0, 1.0);
    vec3 d_luz_1 = posicion_luz_1 - p;
    vec3 dir_luz_1 = normalize(d_luz_1);
    float dst_luz_1 = length(d_luz_1);
    if (SphereMarching(p, dir_luz_1, dst_luz_1) >= dst_luz_1) {
        intensidad += dot01(d_luz_1, normal);
        vec3 r_luz_1 = reflect(-d_luz_1, normal);
        intensidad += h3(dot01(r_luz_1, -direccion));
    }
    vec3 dir_luz_2 = -normalize(vec3(1.0, 0.0, 0.0));
    if (SphereMarching(p, dir_luz_2, MAXIMO) >= MAXIMO) {
        intensidad += dot01(dir_luz_2, normal);
    }
    return clamp(intensidad, 0.0, 1.0);
}

void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 uv = (fragCoord - iResolution.xy * 0.5) / min(iResolution.y, iResolution.x);
    vec3 ojo = vec3(0.0, 0.0, -1.0);
    vec3 pantalla = vec3(uv, 0.0);
    vec3 direccion = normalize(pantalla - ojo);
    float distancia = SphereMarching(ojo, direccion, MAXIMO);
    vec3 color = vec3(0.0);
    if (distancia < MAXIMO) {
        vec3 p = ojo + direccion * distancia;
        color = vec3(ModeloIluminacion(direccion, p));
    }
    fragColor = vec4(color, 1.0);
}
