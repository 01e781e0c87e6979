# The merge of scripts/k8s-study.yaml's parts: apply after job/mclab-study is complete
#   kubectl wait --for=condition=complete --timeout=24h job/mclab-study
#   kubectl apply -f scripts/k8s-study-merge.yaml
# A missing or foreign part makes it fail with one line (kubectl logs job/mclab-study-merge).
apiVersion: batch/v1
kind: Job
metadata:
  name: mclab-study-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: mclab:latest
          env:
            - name: N
              value: "16"
          command: ["/bin/sh", "-c"]
          args:
            - parts="";
              for i in $(seq "$N"); do parts="$parts /data/study.parts/part-$i-of-$N.json"; done;
              exec mclab merge $parts --out /data/study
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: mclab-study-data
